#pragma once
// `egom2p demo`'s runner: the stages of pipeline/demo_stages.h, each this executable run as a
// child process with its log in <out>/logs/<stage>.log. A stage that finished in an earlier run
// with the same command line and config files is reused; one whose command line or configs
// changed starts from scratch, and so does every stage that reads the outputs of one that ran
// (delete <out>/.demo/<stage>.done to redo a stage and the ones that read it). The report goes to
// <out>/report.md and report.html.

#include <string>
#include <vector>

namespace egom2p::pipeline {

struct DemoRequest {
  std::string config_file = "configs/demo.yaml";
  std::vector<std::string> overrides;  // --set key=value
  bool quick = false;                  // every step budget times demo.quick, into <out>_quick
  std::string out;                     // empty: the config's out
};

/// Runs (or reuses) every stage and writes the report; DataError naming the stage, its log's last
/// lines and its command line when a stage fails.
void run_demo(const DemoRequest& request);

}  // namespace egom2p::pipeline
