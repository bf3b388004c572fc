#include "lib/report/figure.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <thread>

#include "lib/common/file_io.h"

extern char** environ;

namespace samara::report {
namespace {

namespace fs = std::filesystem;

// gnuplot's single-quoted strings take everything literally but a doubled
// quote; a label is one line.
std::string Quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

bool IsColor(const std::string& c) {
  if (c.size() != 7 || c[0] != '#') return false;
  for (std::size_t i = 1; i < c.size(); ++i) {
    if (!std::isxdigit(static_cast<unsigned char>(c[i]))) return false;
  }
  return true;
}

std::string Join(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).string();
}

// A running gnuplot: its pid and the file its stderr goes to.
struct Child {
  pid_t pid = -1;
  std::string err_path;
};

Result<Child> Spawn(const std::string& gnuplot, const std::string& dir, const std::string& script,
                    const std::string& err_name) {
  Child child;
  child.err_path = Join(dir, err_name);
  std::vector<std::string> args = {gnuplot, script};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, child.err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  const int rc = posix_spawn(&child.pid, gnuplot.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    return UnavailableError(fmt::format("cannot run {}: {}", gnuplot, std::strerror(rc)));
  }
  return child;
}

// Waits up to `timeout`; a gnuplot that has not finished by then is killed.
Status Wait(const Child& child, const std::string& what) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(child.pid, &status, WNOHANG);
    if (r == child.pid) break;
    if (r < 0 && errno != EINTR) return InternalError(fmt::format("{}: waitpid failed", what));
    if (Clock::now() > deadline) {
      kill(child.pid, SIGKILL);
      while (waitpid(child.pid, &status, 0) < 0 && errno == EINTR) {
      }
      return DeadlineExceededError(fmt::format("{}: gnuplot did not finish within 60 s", what));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Result<std::string> err = ReadFileToString(child.err_path, 1 << 20);
  std::error_code ec;
  fs::remove(child.err_path, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string first = err.ok() ? *err : "";
    // gnuplot's message: the last non-empty line says what went wrong.
    while (!first.empty() && (first.back() == '\n' || first.back() == ' ')) first.pop_back();
    const auto nl = first.rfind('\n');
    if (nl != std::string::npos) first = first.substr(nl + 1);
    return InternalError(
        fmt::format("{}: gnuplot failed{}{}", what, first.empty() ? "" : ": ", first));
  }
  return Status::Ok();
}

struct Job {
  std::string stem;
  RenderedFigure files;
  std::optional<PendingFile> data, png, svg;  // gnuplot reads and writes their temporary files
  std::string tmp_script;
  Child child;
  Status status;
};

}  // namespace

std::optional<GnuplotInfo> ConfiguredGnuplot() {
#ifdef SAMARA_GNUPLOT_PATH
  const std::string path = SAMARA_GNUPLOT_PATH;
  if (!path.empty() && access(path.c_str(), X_OK) == 0) {
    return GnuplotInfo{path, SAMARA_GNUPLOT_VERSION};
  }
#endif
  return std::nullopt;
}

Status ValidateFigure(const Figure& f) {
  if (f.width_px < 100 || f.width_px > 10000 || f.height_px < 100 || f.height_px > 10000) {
    return OutOfRangeError(fmt::format("figure '{}': size {}x{} px outside 100..10000", f.title,
                                       f.width_px, f.height_px));
  }
  int points = 0;
  for (const Series& s : f.series) {
    if (s.x.size() != s.y.size() || (!s.y_error.empty() && s.y_error.size() != s.y.size())) {
      return InvalidArgumentError(
          fmt::format("figure '{}', series '{}': x, y and y_error sizes differ", f.title, s.label));
    }
    if (!s.color.empty() && !IsColor(s.color)) {
      return InvalidArgumentError(fmt::format(
          "figure '{}', series '{}': colour '{}' is not #rrggbb", f.title, s.label, s.color));
    }
    if (!std::isfinite(s.line_width) || s.line_width <= 0.0) {
      return InvalidArgumentError(fmt::format("figure '{}': bad line width", f.title));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const bool gap = std::isnan(s.y[i]);
      if (!std::isfinite(s.x[i]) || (!gap && !std::isfinite(s.y[i])) ||
          (!s.y_error.empty() && !std::isfinite(s.y_error[i]))) {
        return InvalidArgumentError(fmt::format("figure '{}', series '{}': point {} is not finite",
                                                f.title, s.label, i + 1));
      }
      if (gap) continue;
      if ((f.x.log && !(s.x[i] > 0.0)) || (f.y.log && !(s.y[i] > 0.0))) {
        return OutOfRangeError(
            fmt::format("figure '{}', series '{}': point {} is not positive on a log axis", f.title,
                        s.label, i + 1));
      }
      ++points;
    }
  }
  if (points == 0) return InvalidArgumentError(fmt::format("figure '{}': no data", f.title));
  for (const Span& s : f.spans) {
    if (!std::isfinite(s.x_min) || !std::isfinite(s.x_max) || !(s.x_min < s.x_max) ||
        !IsColor(s.color)) {
      return InvalidArgumentError(fmt::format("figure '{}': bad span", f.title));
    }
  }
  for (const Axis* a : {&f.x, &f.y}) {
    if ((a->min && !std::isfinite(*a->min)) || (a->max && !std::isfinite(*a->max)) ||
        (a->min && a->max && !(*a->min < *a->max)) || (a->log && a->min && !(*a->min > 0.0))) {
      return InvalidArgumentError(fmt::format("figure '{}': bad axis range", f.title));
    }
  }
  return Status::Ok();
}

std::string GnuplotData(const Figure& f) {
  std::string out = fmt::format("# {}\n", f.title);
  for (std::size_t k = 0; k < f.series.size(); ++k) {
    const Series& s = f.series[k];
    if (k > 0) out += "\n\n";
    out += fmt::format("# series {}: {}\n", k, s.label);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::isnan(s.y[i])) {
        out += "\n";  // a single blank line breaks the line here
        continue;
      }
      out += fmt::format("{:.17g} {:.17g}", s.x[i], s.y[i]);
      if (!s.y_error.empty()) out += fmt::format(" {:.17g}", s.y_error[i]);
      out += "\n";
    }
  }
  return out;
}

std::string GnuplotScript(const Figure& f, const std::string& data_file,
                          const std::string& png_file, const std::string& svg_file) {
  std::string s;
  s += "# Written by samara (lib/report); run `gnuplot " + std::string("THIS_FILE") +
       "` in this folder to redraw.\n";
  s += "set encoding utf8\n";
  s += fmt::format("set terminal pngcairo size {},{} noenhanced\n", f.width_px, f.height_px);
  s += "set output " + Quote(png_file) + "\n";
  s += "set title " + Quote(f.title) + " noenhanced\n";
  s += "set xlabel " + Quote(f.x.label) + " noenhanced\n";
  s += "set ylabel " + Quote(f.y.label) + " noenhanced\n";
  s += "set grid\n";
  if (f.legend == "off") {
    s += "unset key\n";
  } else {
    s += "set key " + f.legend + " noenhanced\n";
  }
  if (f.x.log) s += "set logscale x\n";
  if (f.y.log) s += "set logscale y\n";
  auto range = [](const Axis& a) {
    return fmt::format("[{}:{}]", a.min ? fmt::format("{:.17g}", *a.min) : "*",
                       a.max ? fmt::format("{:.17g}", *a.max) : "*");
  };
  s += "set xrange " + range(f.x) + "\n";
  s += "set yrange " + range(f.y) + "\n";
  int object = 1;
  for (const Span& span : f.spans) {
    s += fmt::format(
        "set object {} rect from {:.17g}, graph 0 to {:.17g}, graph 1 behind fc rgb '{}' "
        "fs transparent solid 0.15 noborder\n",
        object++, span.x_min, span.x_max, span.color);
    if (!span.label.empty()) {
      s += fmt::format("set label {} at {:.17g}, graph 0.96 center noenhanced\n", Quote(span.label),
                       0.5 * (span.x_min + span.x_max));
    }
  }
  s += "plot ";
  bool first = true;
  for (std::size_t k = 0; k < f.series.size(); ++k) {
    const Series& ser = f.series[k];
    if (ser.x.empty()) continue;
    if (!first) s += ", \\\n     ";
    first = false;
    const bool errors = !ser.y_error.empty();
    std::string with;
    switch (ser.style) {
      case SeriesStyle::kPoints:
        with = errors ? "yerrorbars pt 7 ps 0.8" : "points pt 7 ps 0.8";
        break;
      case SeriesStyle::kLines:
        with = errors ? "yerrorlines pt 7 ps 0.5" : "lines";
        break;
      case SeriesStyle::kLinesPoints:
        with = errors ? "yerrorlines pt 7 ps 0.8" : "linespoints pt 7 ps 0.8";
        break;
    }
    s += fmt::format("{} index {} using 1:2{} with {} lw {:g}", Quote(data_file), k,
                     errors ? ":3" : "", with, ser.line_width);
    if (ser.dashed) s += " dt 2";
    if (!ser.color.empty()) s += " lc rgb '" + ser.color + "'";
    s += " title " + Quote(ser.label);
  }
  s += "\n";
  s += fmt::format("set terminal svg size {},{} dynamic noenhanced\n", f.width_px, f.height_px);
  s += "set output " + Quote(svg_file) + "\n";
  s += "replot\n";
  s += "unset output\n";
  return s;
}

FigureRenderer::FigureRenderer(std::optional<GnuplotInfo> gnuplot) : gnuplot_(std::move(gnuplot)) {
  if (gnuplot_ && access(gnuplot_->path.c_str(), X_OK) != 0) gnuplot_.reset();
}

std::string FigureRenderer::warning() const {
  if (gnuplot_) return {};
  return "gnuplot was not found when samara was built (install gnuplot-nox and reconfigure): "
         "figures are skipped";
}

RenderedFigure FigureRenderer::FilesFor(const std::string& stem) {
  return {stem + ".png", stem + ".svg", stem + ".dat", stem + ".gp"};
}

Result<RenderedFigure> FigureRenderer::Render(const Figure& figure, const std::string& dir,
                                              const std::string& stem,
                                              ExistingOutput existing) const {
  std::vector<Result<RenderedFigure>> r = RenderAll({{stem, figure}}, dir, existing, 1);
  return std::move(r.front());
}

std::vector<Result<RenderedFigure>> FigureRenderer::RenderAll(
    const std::vector<std::pair<std::string, Figure>>& figures, const std::string& dir,
    ExistingOutput existing, int jobs) const {
  std::vector<Job> work(figures.size());
  // Prepare: validate, check for existing files, write data and scripts,
  // open the image outputs under temporary names.
  for (std::size_t k = 0; k < figures.size(); ++k) {
    Job& job = work[k];
    const auto& [stem, figure] = figures[k];
    job.stem = stem;
    if (!gnuplot_) {
      job.status = UnavailableError(warning());
      continue;
    }
    if (stem.empty() || stem.find('/') != std::string::npos || stem[0] == '.') {
      job.status =
          InvalidArgumentError(fmt::format("figure file name '{}' is not a plain name", stem));
      continue;
    }
    job.status = ValidateFigure(figure);
    if (!job.status.ok()) continue;
    job.files = FilesFor(stem);
    if (existing == ExistingOutput::kRefuse) {
      for (const std::string& name :
           {job.files.png, job.files.svg, job.files.data, job.files.script}) {
        if (NameExists(Join(dir, name))) {
          job.status = ExistsError(Join(dir, name));
          break;
        }
      }
      if (!job.status.ok()) continue;
    }
    Result<PendingFile> data = PendingFile::Create(Join(dir, job.files.data));
    Result<PendingFile> png = PendingFile::Create(Join(dir, job.files.png));
    Result<PendingFile> svg = PendingFile::Create(Join(dir, job.files.svg));
    for (const auto* r : {&data, &png, &svg}) {
      if (!r->ok() && job.status.ok()) job.status = r->status();
    }
    if (!job.status.ok()) continue;
    job.data = std::move(*data);
    job.png = std::move(*png);
    job.svg = std::move(*svg);
    job.status = job.data->Write(GnuplotData(figure));  // unbuffered: gnuplot reads it next
    if (!job.status.ok()) continue;
    auto name = [](const PendingFile& f) { return fs::path(f.temp_path()).filename().string(); };
    job.tmp_script = "." + stem + ".gp.tmp";
    job.status =
        WriteFileAtomically(Join(dir, job.tmp_script),
                            GnuplotScript(figure, name(*job.data), name(*job.png), name(*job.svg)));
  }
  // Run: at most `jobs` gnuplots at a time; name the files when one is done.
  jobs = std::max(1, jobs);
  std::vector<std::size_t> running;
  auto finish = [&](std::size_t k) {
    Job& job = work[k];
    job.status = Wait(job.child, Join(dir, job.files.png));
    std::error_code ec;
    fs::remove(Join(dir, job.tmp_script), ec);
    if (!job.status.ok()) return;
    std::string script =
        GnuplotScript(figures[k].second, job.files.data, job.files.png, job.files.svg);
    const auto at = script.find("THIS_FILE");
    if (at != std::string::npos) script.replace(at, 9, job.files.script);
    job.status = job.data->Commit(existing);
    if (job.status.ok())
      job.status = WriteOutputFile(Join(dir, job.files.script), script, existing);
    if (job.status.ok()) job.status = job.png->Commit(existing);
    if (job.status.ok()) job.status = job.svg->Commit(existing);
  };
  for (std::size_t k = 0; k < work.size(); ++k) {
    if (!work[k].status.ok()) continue;
    if (static_cast<int>(running.size()) >= jobs) {
      finish(running.front());
      running.erase(running.begin());
    }
    Result<Child> child =
        Spawn(gnuplot_->path, dir, work[k].tmp_script, "." + work[k].stem + ".err");
    if (!child.ok()) {
      work[k].status = child.status();
      std::error_code ec;
      fs::remove(Join(dir, work[k].tmp_script), ec);
      continue;
    }
    work[k].child = *child;
    running.push_back(k);
  }
  for (std::size_t k : running) finish(k);
  std::vector<Result<RenderedFigure>> out;
  for (Job& job : work) {
    // A figure that failed leaves none of its files (PendingFile removes
    // its temporary file unless committed).
    if (job.status.ok()) {
      out.push_back(job.files);
    } else {
      out.push_back(job.status);
    }
  }
  return out;
}

}  // namespace samara::report
