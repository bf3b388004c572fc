#include "drivers/runtime/threaded_supply.h"

#include <chrono>
#include <utility>

namespace samara::runtime {

ThreadedSupply::ThreadedSupply(std::unique_ptr<drivers::BenchSupply> inner)
    : drivers::BenchSupply(inner->name()), inner_(std::move(inner)) {}

ThreadedSupply::~ThreadedSupply() { (void)Stop(); }

Result<std::string> ThreadedSupply::Identify() {
  std::lock_guard<std::mutex> lock(mu_);
  if (running_) return FailedPreconditionError(name() + ": identify while running");
  return inner_->Identify();
}

Status ThreadedSupply::WorkerError() const {
  std::lock_guard<std::mutex> lock(mu_);
  return worker_error_;
}

Status ThreadedSupply::SetVoltage(int channel, double voltage_V) {
  SAMARA_RETURN_IF_ERROR(WorkerError());
  std::lock_guard<std::mutex> lock(mu_);
  pending_voltage_V_[channel] = voltage_V;
  wake_.notify_one();
  return Status::Ok();
}

Status ThreadedSupply::SetCurrentLimit(int channel, double current_A) {
  SAMARA_RETURN_IF_ERROR(WorkerError());
  std::lock_guard<std::mutex> lock(mu_);
  pending_current_A_[channel] = current_A;
  wake_.notify_one();
  return Status::Ok();
}

Status ThreadedSupply::SetOutput(bool on) {
  SAMARA_RETURN_IF_ERROR(WorkerError());
  std::lock_guard<std::mutex> lock(mu_);
  pending_output_ = on;
  wake_.notify_one();
  return Status::Ok();
}

Result<drivers::SupplyChannelState> ThreadedSupply::ReadChannel(int channel) {
  SAMARA_RETURN_IF_ERROR(WorkerError());
  std::lock_guard<std::mutex> lock(mu_);
  auto it = readings_.find(channel);
  if (it == readings_.end()) {
    if (channel < 1 || channel > inner_->channel_count()) {
      return OutOfRangeError(name() + ": no channel " + std::to_string(channel));
    }
    return UnavailableError(name() + ": no reading of channel " + std::to_string(channel) + " yet");
  }
  return it->second;
}

Result<bool> ThreadedSupply::ReadBackOutputsOff() {
  std::lock_guard<std::mutex> lock(mu_);
  if (running_ || worker_.joinable()) return FailedPreconditionError(name() + ": read-back while running");
  return inner_->ReadBackOutputsOff();
}

drivers::DeviceCounters ThreadedSupply::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return inner_->counters();
}

bool ThreadedSupply::idle() const {
  std::lock_guard<std::mutex> lock(mu_);
  return !busy_ && pending_voltage_V_.empty() && pending_current_A_.empty() && !pending_output_;
}

Status ThreadedSupply::OnConfigure() { return inner_->Configure(); }

Status ThreadedSupply::OnStart() {
  SAMARA_RETURN_IF_ERROR(inner_->Start());
  std::unique_lock<std::mutex> lock(mu_);
  worker_error_ = Status::Ok();
  readings_.clear();
  running_ = true;
  worker_ = std::thread([this] { WorkerMain(); });
  // Start returns once every channel has been read, so the runtime always
  // has a state to publish.
  constexpr auto kFirstReadingTimeout = std::chrono::seconds(5);
  const int channels = inner_->channel_count();
  const bool ready = first_reading_.wait_for(lock, kFirstReadingTimeout, [&] {
    return !worker_error_.ok() || static_cast<int>(readings_.size()) >= channels;
  });
  if (!worker_error_.ok()) return worker_error_;
  if (!ready) return DeadlineExceededError(name() + ": no reading within 5 s of start");
  return Status::Ok();
}

Status ThreadedSupply::OnStop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    running_ = false;
    pending_voltage_V_.clear();
    pending_current_A_.clear();
    pending_output_.reset();
    wake_.notify_one();
  }
  if (worker_.joinable()) worker_.join();
  // The wrapped device's stop is the safe state (outputs off, checked).
  return inner_->Stop();
}

void ThreadedSupply::WorkerMain() {
  // Readings are polled this often when nothing is queued; the driver
  // itself enforces the instrument's own minimum intervals.
  constexpr auto kPollInterval = std::chrono::milliseconds(100);
  std::unique_lock<std::mutex> lock(mu_);
  while (running_) {
    std::map<int, double> current = std::exchange(pending_current_A_, {});
    std::map<int, double> voltage = std::exchange(pending_voltage_V_, {});
    std::optional<bool> output = std::exchange(pending_output_, std::nullopt);
    busy_ = true;
    lock.unlock();

    // Limits before voltages before the output, as an operator would.
    Status s;
    for (const auto& [ch, a] : current) if (s.ok()) s = inner_->SetCurrentLimit(ch, a);
    for (const auto& [ch, v] : voltage) if (s.ok()) s = inner_->SetVoltage(ch, v);
    if (s.ok() && output) s = inner_->SetOutput(*output);
    std::map<int, drivers::SupplyChannelState> fresh;
    for (int ch = 1; s.ok() && ch <= inner_->channel_count(); ++ch) {
      Result<drivers::SupplyChannelState> r = inner_->ReadChannel(ch);
      if (r.ok()) {
        fresh[ch] = *r;
      } else {
        s = r.status();
      }
    }

    lock.lock();
    busy_ = false;
    for (auto& [ch, st] : fresh) readings_[ch] = st;
    first_reading_.notify_all();
    if (!s.ok()) {
      worker_error_ = s;
      running_ = false;
      first_reading_.notify_all();
      break;
    }
    wake_.wait_for(lock, kPollInterval, [this] {
      return !running_ || !pending_voltage_V_.empty() || !pending_current_A_.empty() ||
             pending_output_.has_value();
    });
  }
}

}  // namespace samara::runtime
