// A CAN log parsed on a reader thread while the caller consumes its frames, in order.
//
// `sideslip estimate --log` runs the ECU application over every frame of a log. Read in one go
// (read_log), parsing and the application run one after the other on one core; here the reader
// thread parses the next batches while the caller runs the application on the current one, so a
// two-core host does both at once (BENCHMARKS.md, pipeline/asc_stream_to_estimate). The
// frames, their order, and the error of a malformed log are those of read_log(); the error
// reaches the caller after the frames before it (tests/canlog/log_stream_test.cpp). candump and
// ASC are parsed as the caller goes; a BLF is inflated and read whole on the reader thread first
// (its frames then stream), so for BLF nothing is handed out before its error. One caller thread.
#pragma once

#include <array>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "canlog/vector_log.hpp"
#include "sideslip/hal/can_frame.hpp"

namespace sideslip::canlog {

class LogStream {
 public:
  // Starts the reader thread over text (the whole log, which must outlive the stream), format by
  // content as read_log(). batch_frames: frames per batch handed to the caller (0 counts as 1).
  LogStream(std::string_view text, std::string file_name, std::size_t batch_frames = 4096);
  // A temporary string would be gone while the reader still parses it: open() owns the bytes.
  LogStream(std::string&& text, std::string file_name, std::size_t batch_frames = 4096) = delete;
  // Reads the file (std::runtime_error naming it when it cannot) into the stream, then as above.
  static std::unique_ptr<LogStream> open(const std::string& path, std::size_t batch_frames = 4096);
  ~LogStream();  // stops the reader (also mid-log) and joins it
  LogStream(const LogStream&) = delete;
  LogStream& operator=(const LogStream&) = delete;
  LogStream(LogStream&&) = delete;
  LogStream& operator=(LogStream&&) = delete;

  // The next batch of frames (never empty), valid until the next call; nullptr at the end of the
  // log. Throws the reader's error (CandumpParseError or LogParseError, naming file and line or
  // byte offset) once every frame before the bad one has been handed out.
  const std::vector<hal::TimedCanFrame>* next_batch();

  LogFormat format() const noexcept { return format_; }
  std::size_t frames_handed_out() const noexcept { return handed_out_; }
  // Lines or objects the reader skipped (ASC ErrorFrame lines, BLF objects that are not CAN
  // frames), as ReadResult::skipped_count; final once next_batch() has returned nullptr.
  std::size_t skipped_count() const;

 private:
  // Four batches: the caller's, one being filled, and two ready, so neither side waits on the
  // other's jitter.
  static constexpr std::size_t kSlots = 4;
  enum class SlotState : unsigned char { kFree, kReady, kInUse };
  struct Slot {
    std::vector<hal::TimedCanFrame> frames;
    SlotState state{SlotState::kFree};
  };

  void read_all();  // the reader thread
  // Appends to the slot being filled; a full slot becomes ready and the reader waits for the
  // next one to be free. False: the destructor asked the reader to stop.
  bool push(const hal::TimedCanFrame& f);

  struct Owning {};  // tags the constructor open() uses, which keeps the file's bytes
  LogStream(Owning, std::string owned, std::string file_name, std::size_t batch_frames);

  std::string owned_;  // open(): the file's bytes
  std::string_view text_;
  std::string file_name_;
  LogFormat format_{LogFormat::kUnknown};
  std::size_t batch_frames_;
  std::array<Slot, kSlots> slots_{};
  std::size_t fill_{0};         // reader: the slot it fills
  std::size_t consume_{0};      // caller: the next slot to hand out
  std::size_t in_use_{kSlots};  // caller: the slot it holds (kSlots: none)
  std::size_t handed_out_{0};
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool done_{false};          // guarded: the reader has published its last batch
  bool stop_{false};          // guarded: the destructor asks the reader to stop
  std::size_t skipped_{0};    // guarded
  std::exception_ptr error_;  // guarded
  std::thread reader_;        // last: started once every member above is initialised
};

}  // namespace sideslip::canlog
