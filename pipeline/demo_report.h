#pragma once
// The demo's report (`egom2p demo`, last stage): report.md and report.html in the demo folder,
// with the pictures under report/, all drawn from that run's outputs.

#include <string>
#include <vector>

namespace egom2p::pipeline {

/// What the demo ran: one row per stage.
struct StageRecord {
  std::string name, what;
  bool skipped = false;  // done by an earlier run of the demo
  double seconds = 0;    // this run's, or the earlier run's when skipped
};

struct DemoRun {
  std::string out;       // the demo folder
  std::string settings;  // the resolved demo config (YAML)
  std::vector<StageRecord> stages;
  std::vector<std::string> modalities;     // of the tokenizers, in the demo config's order
  std::string clip;                        // the clip predicted and reconstructed
  std::vector<std::string> predict_tasks;  // conditions->target, each in <out>/predict/<conditions>-<target>
};

/// Writes <out>/report.md, <out>/report.html and <out>/report/*.png; returns the markdown's path.
/// DataError naming the file when a stage's output is missing or unreadable.
std::string write_demo_report(const DemoRun& run);

/// Minimal markdown -> HTML for what the report uses: headings, pipe tables, images, code fences,
/// lists and paragraphs (escaped).
std::string markdown_to_html(const std::string& markdown, const std::string& title);

}  // namespace egom2p::pipeline
