#pragma once
// Video panels side by side as one mp4: predict's visualization (conditions | prediction) and
// tokenizer eval's side_by_side.mp4 (input | reconstruction).

#include <string>
#include <utility>
#include <vector>

namespace egom2p {
class Modality;
struct ClipSignal;
}  // namespace egom2p

namespace egom2p::pipeline {

/// A modality and one clip's signal of it (shape modality.signal()).
using Panel = std::pair<const Modality*, const ClipSignal*>;

/// Writes `path` (atomically, yuv420p H.264 at the first panel's frame rate): each frame the
/// video panels rendered at that time, left to right, each resized to the first's size; a stream
/// `overlay` (when given) drawn over the first panel.
void write_panel_video(const std::string& path, const std::vector<Panel>& panels, const Panel* overlay = nullptr);

}  // namespace egom2p::pipeline
