#pragma once
// TensorBoard event files of scalars, written without TensorFlow: TFRecord framing (u64 length,
// masked CRC-32C of the length, the record, masked CRC-32C of the record) around hand-encoded
// `Event` protocol buffers (wall_time = 1, step = 2, file_version = 3, summary = 5;
// Summary.value = 1; Value.tag = 1, Value.simple_value = 2). TensorBoard reads the folder.

#include <cstdint>
#include <fstream>
#include <string>

namespace egom2p {

/// The bytes of one TFRecord holding `data`.
std::string tfrecord(const std::string& data);
/// An Event proto with the file version ("brain.Event:2").
std::string event_file_version(double wall_time);
/// An Event proto with one scalar summary value.
std::string event_scalar(double wall_time, int64_t step, const std::string& tag, float value);

/// Appends scalar events to `<dir>/events.out.tfevents.<seconds>.<host>` (a new file per
/// writer, as TensorBoard expects), flushed after each step's scalars.
class TensorBoardWriter {
 public:
  explicit TensorBoardWriter(const std::string& dir);
  void scalar(const std::string& tag, float value, int64_t step);
  void flush();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

}  // namespace egom2p
