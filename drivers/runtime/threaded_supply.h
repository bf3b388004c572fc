// A bench supply driven from its own thread. A real supply answers slowly
// (the GPD-3303S needs ≈ 80 ms a query and ≈ 0.5 s for an output change
// with read-back), and the control loop must keep feeding the turntable's
// watchdog (0.5 s) meanwhile, so the runtime never calls such a device
// directly: setpoints are queued (the latest per channel wins) and applied
// by a worker, which also polls the readings; ReadChannel returns the latest
// reading. A failure in the worker is returned by the next call, so the
// runtime faults the device as it would a synchronous one.
//
// Stop() is synchronous: it ends the worker and stops the wrapped device,
// whose own stop switches the outputs off and checks it.
#pragma once

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "drivers/interfaces/devices.h"

namespace samara::runtime {

class ThreadedSupply final : public drivers::BenchSupply {
 public:
  explicit ThreadedSupply(std::unique_ptr<drivers::BenchSupply> inner);
  ~ThreadedSupply() override;

  Result<std::string> Identify() override;
  Status SetVoltage(int channel, double voltage_V) override;
  Status SetCurrentLimit(int channel, double current_A) override;
  Status SetOutput(bool on) override;
  // The latest reading of the channel (Start() waits for the first).
  Result<drivers::SupplyChannelState> ReadChannel(int channel) override;
  int channel_count() const override { return inner_->channel_count(); }
  // The wrapped device's, once stopped (the worker no longer owns the line).
  Result<bool> ReadBackOutputsOff() override;
  drivers::DeviceCounters counters() const override;
  std::optional<drivers::SupplyChannelRange> ChannelRange(int channel) const override {
    return inner_->ChannelRange(channel);
  }
  // The worker's first error (a refused setpoint, a lost port), OK while it
  // runs clean: the control loop asks every tick, so a refusal ends the run
  // at once rather than at the next reading.
  Status health() const { return WorkerError(); }

  // Setpoints queued and not yet on the wire (for tests).
  bool idle() const;

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  void WorkerMain();
  // The first error of the worker, if any (sticky until the next start).
  Status WorkerError() const;

  std::unique_ptr<drivers::BenchSupply> inner_;
  mutable std::mutex mu_;
  std::condition_variable wake_;
  std::condition_variable first_reading_;
  bool running_ = false;
  bool busy_ = false;
  std::map<int, double> pending_voltage_V_;
  std::map<int, double> pending_current_A_;
  std::optional<bool> pending_output_;
  std::map<int, drivers::SupplyChannelState> readings_;
  Status worker_error_;
  std::thread worker_;
};

}  // namespace samara::runtime
