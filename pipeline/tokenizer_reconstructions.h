#pragma once
// `egom2p tokenizer eval --write DIR`: what a tokenizer gives back of its input, as files to look
// at. A PSNR says how far a reconstruction is from its input, not what is missing (the colour,
// small objects); the pictures do.

#include <ATen/core/Tensor.h>

#include <string>
#include <vector>

namespace egom2p {
class Modality;
struct ClipSignal;
}  // namespace egom2p

namespace egom2p::pipeline {

/// Writes one clip's reconstruction into `dir` (created): the modality's export files (an mp4,
/// 16-bit frames, a CSV, a TUM trajectory) and, for a video modality, side_by_side.mp4 with the
/// input left and the reconstruction right. Both signals have the modality's shape (one clip);
/// the reconstruction takes the input's validity. Returns the files written.
std::vector<std::string> write_reconstruction(const Modality& modality, const ClipSignal& input,
                                              const at::Tensor& reconstruction, const std::string& dir);

}  // namespace egom2p::pipeline
