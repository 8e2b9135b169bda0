#include "pipeline/tokenizer_reconstructions.h"

#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "pipeline/panel_video.h"

#include <ATen/ATen.h>

#include <filesystem>

namespace egom2p::pipeline {

std::vector<std::string> write_reconstruction(const Modality& modality, const ClipSignal& input,
                                              const at::Tensor& reconstruction, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const ClipSignal rec{reconstruction.to(at::kFloat).cpu(), input.valid, input.range};
  std::vector<std::string> written = modality.export_files(rec, dir);
  if (modality.kind() != ModalityKind::kVideo) return written;
  const std::string path = dir + "/side_by_side.mp4";
  write_panel_video(path, {{&modality, &input}, {&modality, &rec}});
  written.push_back(path);
  return written;
}

}  // namespace egom2p::pipeline
