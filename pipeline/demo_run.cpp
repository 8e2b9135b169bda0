#include "pipeline/demo_run.h"

#include "framework/clips/clip_store.h"
#include "framework/config/config.h"
#include "framework/config/config_writer.h"
#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "pipeline/demo_report.h"
#include "pipeline/demo_stages.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

namespace egom2p::pipeline {
namespace {
namespace fs = std::filesystem;

/// Runs `binary` with `args`, output to `log`; shows one updating progress line.
int run_stage(const fs::path& binary, const std::vector<std::string>& args, const fs::path& log,
              const std::string& label) {
  std::fflush(stdout);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  EGOM2P_CHECK(pid >= 0, IoError, "fork failed starting the demo stage {}", label);
  if (pid == 0) {
    // A killed demo takes its running stage with it instead of leaving it to finish unwatched:
    // the stages write atomically, and a rerun continues a training stage from its last
    // checkpoint (`--resume`, which trims its log to it) and starts any other stage again.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>("egom2p")};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  const bool tty = ::isatty(1);
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (tty) {
      std::printf("\r%s %.0f s", label.c_str(), seconds_since(t0));
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(tty ? 500 : 50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string last_lines(const fs::path& file, size_t n) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  std::string out;
  for (size_t i = lines.size() > n ? lines.size() - n : 0; i < lines.size(); ++i) out += "  " + lines[i] + "\n";
  return out;
}

/// A stage's command line as text, one argument per line (backslashes and newlines escaped, so
/// that two different command lines never give the same text): what `<stage>.command` records.
std::string command_text(const std::vector<std::string>& args) {
  std::string text;
  for (const auto& a : args) {
    for (const char c : a) text += c == '\\' ? "\\\\" : c == '\n' ? "\\n" : std::string(1, c);
    text += '\n';
  }
  return text;
}

/// What `<stage>.command` records: the command line, then every key of each config file it names,
/// resolved with its `base:` chain (`key.path: value` lines, without the keys' docs, so that an
/// edited help text does not count), so that an edited config file counts as other settings too.
std::string stage_fingerprint(const std::vector<std::string>& args) {
  std::string text = command_text(args);
  for (size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] != "--config") continue;
    text += "# " + args[i + 1] + ", resolved:\n";
    try {
      text += ConfigWriter::changed_keys(load_config(args[i + 1]).dump(), "{}");
    } catch (const std::exception& e) {  // the stage itself will refuse it, naming the problem
      text += std::string("# not readable: ") + e.what() + "\n";
    }
  }
  return text;
}

// Stages run or reused so far, and the report they make.
struct DemoProgress {
  fs::path out, binary;
  size_t total = 0;
  std::set<std::string> ran;  // stages that ran in this invocation: the ones that read them cannot be reused
  DemoRun report;
};

// Why a stage that is not reused must start from scratch ("" when it continues as it is).
std::string restart_reason(const DemoStage& s, const DemoProgress& p, const std::string& command, bool& reuse) {
  const fs::path done = p.out / ".demo" / (s.name + ".done"), recorded = p.out / ".demo" / (s.name + ".command");
  const auto changed_input =
      std::find_if(s.reads.begin(), s.reads.end(), [&](const std::string& r) { return p.ran.count(r) > 0; });
  const bool inputs_changed = changed_input != s.reads.end();
  const bool started = fs::exists(recorded);
  const bool same_command = started && read_file_or_empty(recorded) == command;
  const bool finished = fs::exists(done);
  reuse = !inputs_changed && same_command && finished;
  return inputs_changed             ? *changed_input + ", which it reads, ran again"
         : started && !same_command ? "its command line or config differs from the earlier run's"
         : !started && finished     ? "the earlier run did not record its command line"
                                    : "";
}

// A stage is reused when it finished with this very command line and no stage it reads ran
// again. One that started with another command line (other settings, another --quick), or whose
// inputs were just made again, starts from scratch: a training stage would otherwise resume the
// other settings' checkpoint. One that was cut off with the same command line runs again as it
// is, so a training stage continues from its last checkpoint.
void run_or_reuse(const DemoStage& s, size_t index, DemoProgress& p) {
  const fs::path done = p.out / ".demo" / (s.name + ".done"), recorded = p.out / ".demo" / (s.name + ".command");
  const std::string label = fmt::format("[{:>2}/{}] {:<22}", index + 1, p.total, s.name);
  const std::string command = stage_fingerprint(s.args);
  bool reuse = false;
  const std::string why = restart_reason(s, p, command, reuse);
  if (reuse) {
    std::ifstream in(done);
    double seconds = 0;
    in >> seconds;
    p.report.stages.push_back({s.name, s.what, true, seconds});
    fmt::print("{} reused ({:.1f} s in an earlier run)\n", label, seconds);
    return;
  }
  if (!why.empty()) {
    std::string removed;
    for (const auto& path : s.outputs)
      if (fs::exists(path)) {
        fs::remove_all(path);
        removed += (removed.empty() ? " (removed " : ", ") + path.string();
      }
    if (!removed.empty() || fs::exists(recorded) || fs::exists(done))
      fmt::print("{} {}: starting it from scratch{}\n", label, why, removed.empty() ? "" : removed + ")");
    fs::remove(done);
  }
  p.ran.insert(s.name);
  write_file_atomic(recorded, command);
  const fs::path log = p.out / "logs" / (s.name + ".log");
  const auto t0 = std::chrono::steady_clock::now();
  const int code = run_stage(p.binary, s.args, log, label);
  const double seconds = seconds_since(t0);
  if (::isatty(1)) std::printf("\r");
  if (code != 0) {
    std::string line = "egom2p";
    for (const auto& a : s.args) line += " " + a;
    throw DataError(
        fmt::format("demo stage '{}' failed (exit {}) after {:.1f} s; its log {} ends with:\n{}"
                    "the command was: {}",
                    s.name, code, seconds, log.string(), last_lines(log, 8), line));
  }
  write_file_atomic(done, fmt::format("{:.3f}\n", seconds));
  p.report.stages.push_back({s.name, s.what, false, seconds});
  fmt::print("{} done in {:.1f} s: {}\n", label, seconds, s.what);
}

// The report, timed into its own table.
void finish_report(DemoProgress& p, double started_s) {
  const auto t0 = std::chrono::steady_clock::now();
  p.report.stages.push_back({"report", "report.md / report.html with the pictures", false, 0});
  const std::string md = write_demo_report(p.report);
  p.report.stages.back().seconds = seconds_since(t0);
  write_demo_report(p.report);  // again, with the report's own time in its table
  fmt::print("[{:>2}/{}] {:<22} done in {:.1f} s\n", p.total, p.total, "report", p.report.stages.back().seconds);
  fmt::print("demo: finished in {:.1f} s (this run); report: {} and {}\n", started_s, md,
             (p.out / "report.html").string());
}

}  // namespace

void run_demo(const DemoRequest& request) {
  const std::string& file = request.config_file;
  Config config = load_config(file, request.overrides);
  // --quick writes next to the full demo, not over it: the two runs' data, tokenizers and model
  // differ, and each stage's settings are checked, so sharing a folder would redo (and remove)
  // the other's every stage.
  const fs::path out = fs::absolute(!request.out.empty() ? fs::path(request.out)
                                    : request.quick      ? quick_folder(config.out)
                                                         : fs::path(config.out));
  DemoPlan plan = plan_demo(config, file, request.quick, out);
  DemoProgress p;
  p.out = out;
  // The stages run this executable by its path, read now: after a rebuild during the demo, the
  // path holds the new binary that the new shared libraries belong with (/proc/self/exe would
  // stay the old one, and a stage would load the new libraries into it).
  p.binary = fs::read_symlink("/proc/self/exe");
  p.total = plan.stages.size() + 1;
  p.report.out = out.string();
  p.report.settings = config.dump();
  p.report.modalities = plan.modalities;
  p.report.predict_tasks = config.section<DemoConfig>("demo").predict_tasks;
  fs::create_directories(out / "logs");
  fs::create_directories(out / ".demo");
  fmt::print("demo: {} stages into {}{}\n", p.total, out.string(), request.quick ? " (--quick)" : "");
  const auto t_all = std::chrono::steady_clock::now();
  for (size_t i = 0; i < plan.stages.size(); ++i) {
    DemoStage& s = plan.stages[i];
    if (s.takes_clip) {  // predict / reconstruct take the clip, known once curation has run
      if (p.report.clip.empty()) p.report.clip = pick_report_clip(plan.clips, plan.modalities);
      s.args.insert(s.args.begin() + 1, {"--input", p.report.clip});
      for (const auto& set : plan.stage_set) s.args.insert(s.args.end(), {"--set", set});
    }
    run_or_reuse(s, i, p);
  }
  finish_report(p, seconds_since(t_all));
}

}  // namespace egom2p::pipeline
