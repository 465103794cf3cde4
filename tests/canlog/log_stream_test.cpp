// canlog::LogStream (the log parsed on a reader thread, `sideslip estimate --log`) against the
// readers that read a log in one go: the same frames in the same order for candump, Vector ASC
// and BLF, at any batch size; a malformed log hands out exactly the frames before the bad one,
// then the reader's own error; a stream dropped mid-log stops its reader.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
#include "canlog/log_stream.hpp"
#include "canlog/vector_log.hpp"

namespace canlog = sideslip::canlog;
namespace hal = sideslip::hal;

namespace {

// 3,000 frames of mixed kinds: standard and extended IDs, every length 0..8, two interfaces.
std::vector<canlog::LogFrame> mixed_frames() {
  std::vector<canlog::LogFrame> frames;
  std::uint32_t x = 12345U;
  for (int k = 0; k < 3000; ++k) {
    x = x * 1103515245U + 12345U;
    canlog::LogFrame f;
    f.interface_name = (k % 7 == 0) ? "can1" : "can0";
    f.timed.timestamp_us = 1700000000000000LL + 1000LL * k + (x >> 28U);
    f.timed.frame.extended = (k % 5) == 0;
    f.timed.frame.id = f.timed.frame.extended ? (x & 0x1FFFFFFFU) : ((x >> 8U) & 0x7FFU);
    f.timed.frame.len = static_cast<std::uint8_t>(k % 9);
    for (std::uint8_t i = 0; i < f.timed.frame.len; ++i) {
      f.timed.frame.data[i] = static_cast<std::uint8_t>((x >> (i % 4U * 8U)) + i);
    }
    frames.push_back(f);
  }
  return frames;
}

std::string candump_text(const std::vector<canlog::LogFrame>& frames) {
  std::ostringstream os;
  canlog::write_candump(os, frames);
  return os.str();
}

std::string asc_text(const std::vector<canlog::LogFrame>& frames) {
  std::ostringstream os;
  canlog::write_asc(os, frames);
  return os.str();
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every frame the stream hands out, in order.
std::vector<hal::TimedCanFrame> drain(canlog::LogStream* s) {
  std::vector<hal::TimedCanFrame> out;
  while (const std::vector<hal::TimedCanFrame>* b = s->next_batch()) {
    EXPECT_FALSE(b->empty());
    out.insert(out.end(), b->begin(), b->end());
  }
  return out;
}

void expect_same(const std::vector<hal::TimedCanFrame>& got,
                 const std::vector<canlog::LogFrame>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    ASSERT_EQ(got[k].timestamp_us, want[k].timed.timestamp_us) << "frame " << k;
    ASSERT_TRUE(canlog::same_frame(got[k].frame, want[k].timed.frame)) << "frame " << k;
  }
}

constexpr std::size_t kBatchSizes[] = {1, 3, 4096};

TEST(LogStream, CandumpGivesReadCandumpsFramesAtEveryBatchSize) {
  const std::string text = candump_text(mixed_frames());
  const canlog::ReadResult ref = canlog::read_candump(std::string_view(text), "mixed.log");
  ASSERT_EQ(ref.frames.size(), 3000U);
  for (std::size_t batch : kBatchSizes) {
    canlog::LogStream s(text, "mixed.log", batch);
    EXPECT_EQ(s.format(), canlog::LogFormat::kCandump);
    expect_same(drain(&s), ref.frames);
    EXPECT_EQ(s.frames_handed_out(), 3000U);
    EXPECT_EQ(s.skipped_count(), ref.skipped_count);
  }
}

TEST(LogStream, AscGivesReadAscsFramesAtEveryBatchSize) {
  std::string text = asc_text(mixed_frames());
  // Two error frames, which the readers skip and count.
  text.insert(text.rfind("End TriggerBlock"),
              "   9.000000 1  ErrorFrame\n   9.100000 2  ErrorFrame\n");
  const canlog::ReadResult ref = canlog::read_asc(text, "mixed.asc");
  ASSERT_EQ(ref.frames.size(), 3000U);
  ASSERT_EQ(ref.skipped_count, 2U);
  for (std::size_t batch : kBatchSizes) {
    canlog::LogStream s(text, "mixed.asc", batch);
    EXPECT_EQ(s.format(), canlog::LogFormat::kAsc);
    expect_same(drain(&s), ref.frames);
    EXPECT_EQ(s.skipped_count(), ref.skipped_count);
  }
}

TEST(LogStream, BlfGivesReadBlfsFrames) {
  for (const char* name : {"small.blf", "uncompressed.blf"}) {
    const std::string path =
        std::string(SIDESLIP_SOURCE_DIR) + "/tests/fuzz/vector_log/corpus/" + name;
    const std::string bytes = file_bytes(path);
    const canlog::ReadResult ref = canlog::read_blf(bytes, path);
    ASSERT_FALSE(ref.frames.empty()) << name;
    for (std::size_t batch : kBatchSizes) {
      canlog::LogStream s(bytes, path, batch);
      EXPECT_EQ(s.format(), canlog::LogFormat::kBlf);
      expect_same(drain(&s), ref.frames);
      EXPECT_EQ(s.skipped_count(), ref.skipped_count) << name;
    }
  }
}

TEST(LogStream, OpenReadsTheFileAsReadLogDoes) {
  const std::string path =
      std::string(SIDESLIP_SOURCE_DIR) + "/tests/fuzz/vector_log/corpus/small.asc";
  const canlog::ReadResult ref = canlog::read_log(path);
  const auto s = canlog::LogStream::open(path, 2);
  expect_same(drain(s.get()), ref.frames);
  EXPECT_THROW(canlog::LogStream::open("/nonexistent/sideslip.log"), std::runtime_error);
}

TEST(LogStream, EmptyLogEndsAtOnce) {
  canlog::LogStream s(std::string_view(), "empty.log");
  EXPECT_EQ(s.next_batch(), nullptr);
  EXPECT_EQ(s.next_batch(), nullptr);  // and stays ended
  EXPECT_EQ(s.frames_handed_out(), 0U);
}

// The error read_log's reader throws for text, or "" when it reads it.
template <typename Read>
std::string error_of(Read read) {
  try {
    read();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// A bad line after 1,000 good frames: 1,000 frames first, then the same error as the reader.
void expect_error_after_good_frames(const std::string& text, const std::string& name,
                                    const std::string& want_error, std::size_t batch) {
  canlog::LogStream s(text, name, batch);
  std::size_t frames = 0;
  std::string got;
  try {
    while (const std::vector<hal::TimedCanFrame>* b = s.next_batch()) frames += b->size();
  } catch (const std::exception& e) {
    got = e.what();
  }
  EXPECT_EQ(frames, 1000U) << "batch " << batch;
  EXPECT_EQ(got, want_error) << "batch " << batch;
  // And again on the next call: the stream stays failed.
  EXPECT_EQ(error_of([&] { s.next_batch(); }), want_error) << "batch " << batch;
}

TEST(LogStream, CandumpErrorComesAfterTheFramesBeforeIt) {
  std::vector<canlog::LogFrame> frames = mixed_frames();
  frames.resize(1000);
  const std::string text =
      candump_text(frames) + "(1700000000.500000) can0 12#GG\n" + candump_text(mixed_frames());
  const std::string want =
      error_of([&] { canlog::read_candump(std::string_view(text), "bad.log"); });
  ASSERT_NE(want.find("bad.log:1001"), std::string::npos) << want;
  for (std::size_t batch : kBatchSizes)
    expect_error_after_good_frames(text, "bad.log", want, batch);
}

TEST(LogStream, AscErrorComesAfterTheFramesBeforeIt) {
  std::vector<canlog::LogFrame> frames = mixed_frames();
  frames.resize(1000);
  std::string text = asc_text(frames);
  // Before the closing "End TriggerBlock": a frame line with a byte that is not hex.
  text.insert(text.rfind("End TriggerBlock"), "   9.000000 1  12             Rx   d 2 00 ZZ\n");
  const std::string want = error_of([&] { canlog::read_asc(text, "bad.asc"); });
  ASSERT_NE(want.find("bad.asc:"), std::string::npos) << want;
  for (std::size_t batch : kBatchSizes)
    expect_error_after_good_frames(text, "bad.asc", want, batch);
}

TEST(LogStream, TruncatedBlfThrowsReadBlfsError) {
  const std::string path =
      std::string(SIDESLIP_SOURCE_DIR) + "/tests/fuzz/vector_log/corpus/truncated.blf";
  const std::string bytes = file_bytes(path);
  const std::string want = error_of([&] { canlog::read_blf(bytes, path); });
  ASSERT_FALSE(want.empty());
  canlog::LogStream s(bytes, path);
  const std::string got = error_of([&] { drain(&s); });
  EXPECT_EQ(got, want);
}

TEST(LogStream, DroppedBeforeItsFirstBatchStopsItsReader) {
  const std::string text = asc_text(mixed_frames());
  for (int k = 0; k < 50; ++k) {
    const canlog::LogStream s(text, "mixed.asc", 1 + static_cast<std::size_t>(k % 3));
  }
  SUCCEED();  // a hang fails by the ctest timeout; ASan/TSan builds check the teardown
}

TEST(LogStream, DroppedMidLogStopsItsReader) {
  // Batches of one frame: the reader fills the four slots and waits; the destructor must wake
  // and join it (a hang here fails the test by its ctest timeout).
  const std::string text = candump_text(mixed_frames());
  for (int k = 0; k < 50; ++k) {
    canlog::LogStream s(text, "mixed.log", 1);
    const std::vector<hal::TimedCanFrame>* b = s.next_batch();
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->size(), 1U);
  }
}

}  // namespace
