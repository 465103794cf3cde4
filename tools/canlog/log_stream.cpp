#include "canlog/log_stream.hpp"

#include <utility>

namespace sideslip::canlog {

LogStream::LogStream(std::string_view text, std::string file_name, std::size_t batch_frames)
    : text_(text),
      file_name_(std::move(file_name)),
      format_(detect_log_format(text_.substr(0, 4096))),
      batch_frames_(batch_frames == 0 ? 1 : batch_frames) {
  for (Slot& s : slots_) s.frames.reserve(batch_frames_);
  reader_ = std::thread([this] { read_all(); });
}

LogStream::LogStream(Owning /*unused*/, std::string owned, std::string file_name,
                     std::size_t batch_frames)
    : owned_(std::move(owned)),
      text_(owned_),
      file_name_(std::move(file_name)),
      format_(detect_log_format(text_.substr(0, 4096))),
      batch_frames_(batch_frames == 0 ? 1 : batch_frames) {
  for (Slot& s : slots_) s.frames.reserve(batch_frames_);
  reader_ = std::thread([this] { read_all(); });
}

std::unique_ptr<LogStream> LogStream::open(const std::string& path, std::size_t batch_frames) {
  // Not make_unique: the owning constructor is private.
  return std::unique_ptr<LogStream>(
      new LogStream(Owning{}, read_text_file(path), path, batch_frames));
}

LogStream::~LogStream() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  reader_.join();
}

namespace {

// Hands every frame the zero-copy scanner yields to push; false when the consumer stopped the
// stream (the scanner's skipped count is then not needed).
template <typename Scanner, typename Push>
bool scan_into(Scanner* scanner, const Push& push, std::size_t* skipped) {
  LogFrameView v;
  while (scanner->next(&v)) {
    if (!push(v.timed)) return false;
  }
  *skipped = scanner->skipped_count();
  return true;
}

}  // namespace

void LogStream::read_all() {
  std::size_t skipped = 0;
  std::exception_ptr error;
  const auto push_frame = [this](const hal::TimedCanFrame& f) { return push(f); };
  try {
    switch (format_) {
      case LogFormat::kBlf: {  // containers inflated in one go; the frames then stream
        const ReadResult r = read_blf(text_, file_name_);
        for (const LogFrame& f : r.frames) {
          if (!push(f.timed)) return;
        }
        skipped = r.skipped_count;
        break;
      }
      case LogFormat::kAsc: {
        AscScanner scanner(text_, file_name_);
        if (!scan_into(&scanner, push_frame, &skipped)) return;
        break;
      }
      case LogFormat::kCandump:
      case LogFormat::kUnknown: {  // as read_log: candump, whose error names the bad line
        CandumpScanner scanner(text_, file_name_);
        if (!scan_into(&scanner, push_frame, &skipped)) return;
        break;
      }
    }
  } catch (...) {  // handed to the caller after the frames before it
    error = std::current_exception();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (!slots_[fill_].frames.empty()) slots_[fill_].state = SlotState::kReady;
  done_ = true;
  skipped_ = skipped;
  error_ = error;
  lock.unlock();
  changed_.notify_all();
}

bool LogStream::push(const hal::TimedCanFrame& f) {
  std::vector<hal::TimedCanFrame>& batch = slots_[fill_].frames;
  batch.push_back(f);
  if (batch.size() < batch_frames_) return true;
  std::unique_lock<std::mutex> lock(mutex_);
  slots_[fill_].state = SlotState::kReady;
  fill_ = (fill_ + 1) % kSlots;
  changed_.notify_all();
  changed_.wait(lock, [this] { return stop_ || slots_[fill_].state == SlotState::kFree; });
  if (stop_) return false;
  slots_[fill_].frames.clear();
  return true;
}

const std::vector<hal::TimedCanFrame>* LogStream::next_batch() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (in_use_ != kSlots) {
    slots_[in_use_].state = SlotState::kFree;
    in_use_ = kSlots;
    changed_.notify_all();
  }
  changed_.wait(lock, [this] { return done_ || slots_[consume_].state == SlotState::kReady; });
  if (slots_[consume_].state == SlotState::kReady) {
    in_use_ = consume_;
    slots_[in_use_].state = SlotState::kInUse;
    consume_ = (consume_ + 1) % kSlots;
    handed_out_ += slots_[in_use_].frames.size();
    return &slots_[in_use_].frames;
  }
  if (error_) std::rethrow_exception(error_);
  return nullptr;
}

std::size_t LogStream::skipped_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return skipped_;
}

}  // namespace sideslip::canlog
