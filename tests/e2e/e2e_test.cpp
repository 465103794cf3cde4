// E2E layer: CRC-8 SAE J1850 against published check values, the protection layout against
// hand-computed frames (bitwise reference CRC computed outside this code base), and the
// receiver state machine against scripted sequences.
#include "sideslip/hal/e2e.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace {

using sideslip::hal::CanFrame;
using sideslip::hal::crc8_sae_j1850;
using sideslip::hal::crc8_sae_j1850_update;
using sideslip::hal::e2e_protect;
using sideslip::hal::E2eConfig;
using sideslip::hal::E2eProtectStatus;
using sideslip::hal::E2eReceiver;
using sideslip::hal::E2eSender;
using sideslip::hal::E2eStatus;

std::uint8_t crc_of(std::initializer_list<std::uint8_t> bytes) {
  const std::vector<std::uint8_t> v(bytes);
  return crc8_sae_j1850(v.data(), v.size());
}

TEST(Crc8J1850, CheckValue123456789) {
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc8_sae_j1850(text, sizeof text), 0x4B);
}

// AUTOSAR SWS_CRCLibrary, check values of Crc_CalculateCRC8.
TEST(Crc8J1850, AutosarCheckTable) {
  EXPECT_EQ(crc_of({0x00, 0x00, 0x00, 0x00}), 0x59);
  EXPECT_EQ(crc_of({0xF2, 0x01, 0x83}), 0x37);
  EXPECT_EQ(crc_of({0x0F, 0xAA, 0x00, 0x55}), 0x79);
  EXPECT_EQ(crc_of({0x00, 0xFF, 0x55, 0x11}), 0xB8);
  EXPECT_EQ(crc_of({0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}), 0xCB);
  EXPECT_EQ(crc_of({0x92, 0x6B, 0x55}), 0x8C);
  EXPECT_EQ(crc_of({0xFF, 0xFF, 0xFF, 0xFF}), 0x74);
}

TEST(Crc8J1850, EmptyInputIsInitXorOut) {
  EXPECT_EQ(crc8_sae_j1850(nullptr, 0), 0x00);
}

TEST(Crc8J1850, UpdateChainsAcrossBuffers) {
  const std::uint8_t a[] = {0x33, 0x22, 0x55, 0xAA};
  const std::uint8_t b[] = {0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
  const std::uint8_t reg = crc8_sae_j1850_update(crc8_sae_j1850_update(0xFF, a, 4), b, 5);
  EXPECT_EQ(reg ^ 0xFF, 0xCB);
}

CanFrame make_frame(std::initializer_list<std::uint8_t> payload) {
  CanFrame f;
  f.id = 0x123;
  for (const std::uint8_t b : payload) f.data[f.len++] = b;
  return f;
}

// Reference CRCs from an independent bitwise implementation (poly 0x1D, init/xor 0xFF) over
// [id low, id high, payload[1..]]: 34 12 A5 11 22 33 44 55 66 -> 0x1B; CD AB 0F DE -> 0x3A.
TEST(E2eProtect, LayoutMatchesHandComputedFrame) {
  CanFrame f = make_frame({0x00, 0xA0, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66});
  ASSERT_EQ(e2e_protect(&f, 0x1234, 5), E2eProtectStatus::ok);
  EXPECT_EQ(f.data[0], 0x1B);
  EXPECT_EQ(f.data[1], 0xA5);  // high nibble (signal bits) kept, counter in the low nibble
  EXPECT_EQ(f.data[2], 0x11);
  EXPECT_EQ(f.data[7], 0x66);

  CanFrame g = make_frame({0xFF, 0x03, 0xDE});
  ASSERT_EQ(e2e_protect(&g, 0xABCD, 15), E2eProtectStatus::ok);
  EXPECT_EQ(g.data[0], 0x3A);
  EXPECT_EQ(g.data[1], 0x0F);
}

TEST(E2eProtect, BytesBeyondLenAreNotCovered) {
  CanFrame a = make_frame({0, 0, 1, 2});
  CanFrame b = a;
  b.data[4] = 0x99;  // outside len
  ASSERT_EQ(e2e_protect(&a, 7, 1), E2eProtectStatus::ok);
  ASSERT_EQ(e2e_protect(&b, 7, 1), E2eProtectStatus::ok);
  EXPECT_EQ(a.data[0], b.data[0]);
}

TEST(E2eProtect, DataIdChangesCrc) {
  CanFrame a = make_frame({0, 0, 1, 2});
  CanFrame b = a;
  ASSERT_EQ(e2e_protect(&a, 0x0001, 1), E2eProtectStatus::ok);
  ASSERT_EQ(e2e_protect(&b, 0x0100, 1), E2eProtectStatus::ok);  // byte order matters
  EXPECT_NE(a.data[0], b.data[0]);
}

TEST(E2eProtect, RejectsUnprotectableFrames) {
  EXPECT_EQ(e2e_protect(nullptr, 1, 0), E2eProtectStatus::null_frame);
  CanFrame one = make_frame({0x42});
  EXPECT_EQ(e2e_protect(&one, 1, 0), E2eProtectStatus::wrong_length);
  EXPECT_EQ(one.data[0], 0x42);  // untouched
  CanFrame too_long = make_frame({0, 0});
  too_long.len = 65;
  EXPECT_EQ(e2e_protect(&too_long, 1, 0), E2eProtectStatus::wrong_length);
  CanFrame ok = make_frame({0, 0});
  EXPECT_EQ(e2e_protect(&ok, 1, 16), E2eProtectStatus::invalid_counter);
  CanFrame remote = make_frame({0, 0});
  remote.remote = true;
  EXPECT_EQ(e2e_protect(&remote, 1, 0), E2eProtectStatus::not_a_data_frame);
  CanFrame error = make_frame({0, 0});
  error.error = true;
  EXPECT_EQ(e2e_protect(&error, 1, 0), E2eProtectStatus::not_a_data_frame);
}

TEST(E2eProtect, FdFrameCoversAllBytes) {
  CanFrame f;
  f.fd = true;
  f.len = 64;
  for (std::uint8_t i = 0; i < 64; ++i) f.data[i] = i;
  ASSERT_EQ(e2e_protect(&f, 0x0102, 3), E2eProtectStatus::ok);
  std::vector<std::uint8_t> ref = {0x02, 0x01};
  ref.insert(ref.end(), &f.data[1], &f.data[64]);
  EXPECT_EQ(f.data[0], crc8_sae_j1850(ref.data(), ref.size()));
  CanFrame g = f;
  g.data[63] ^= 0x01U;
  EXPECT_NE(sideslip::hal::e2e_crc(g, 0x0102), f.data[0]);
}

TEST(E2eSender, CountsAndWraps) {
  E2eSender sender(0x55);
  std::vector<std::uint8_t> seen;
  for (int i = 0; i < 18; ++i) {
    CanFrame f = make_frame({0, 0, 0});
    ASSERT_EQ(sender.protect(&f), E2eProtectStatus::ok);
    seen.push_back(sideslip::hal::e2e_counter(f));
  }
  const std::vector<std::uint8_t> expected = {0, 1,  2,  3,  4,  5,  6,  7, 8,
                                              9, 10, 11, 12, 13, 14, 15, 0, 1};
  EXPECT_EQ(seen, expected);
  CanFrame bad = make_frame({0});
  EXPECT_EQ(sender.protect(&bad), E2eProtectStatus::wrong_length);
  EXPECT_EQ(sender.next_counter(), 2);  // a failed protection does not consume a counter
}

// ---------------------------------------------------------------------------------------------
// Receiver sequences. Cycle 10 ms, timeout 30 ms, max delta 2, 2 good frames to become valid.
constexpr std::uint16_t kDataId = 0x0321;
constexpr std::int64_t kCycleUs = 10'000;

E2eConfig test_config() {
  E2eConfig c;
  c.data_id = kDataId;
  c.length = 4;
  c.max_delta_counter = 2;
  c.min_ok_frames = 2;
  c.timeout_us = 30'000;
  return c;
}

CanFrame protected_frame(std::uint8_t counter, std::uint16_t data_id = kDataId) {
  CanFrame f = make_frame({0, 0x70, 0xAB, 0xCD});
  EXPECT_EQ(e2e_protect(&f, data_id, counter), E2eProtectStatus::ok);
  return f;
}

// Feeds frames with the given counters one cycle apart and returns the statuses.
std::vector<E2eStatus> feed(E2eReceiver* rx, std::initializer_list<int> counters,
                            std::int64_t* now_us) {
  std::vector<E2eStatus> out;
  for (const int c : counters) {
    out.push_back(rx->on_frame(protected_frame(static_cast<std::uint8_t>(c)), *now_us));
    *now_us += kCycleUs;
  }
  return out;
}

using S = E2eStatus;

TEST(E2eReceiver, StartupNeedsReferencePlusMinOkFrames) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  EXPECT_EQ(feed(&rx, {7, 8, 9, 10}, &t),
            (std::vector<S>{S::initializing, S::initializing, S::ok, S::ok}));
  EXPECT_TRUE(rx.valid());
  EXPECT_EQ(rx.counters().initializing, 2U);
  EXPECT_EQ(rx.counters().ok, 2U);
}

TEST(E2eReceiver, MinOkOneIsValidOnSecondFrame) {
  E2eConfig c = test_config();
  c.min_ok_frames = 1;
  E2eReceiver rx(c);
  std::int64_t t = 0;
  EXPECT_EQ(feed(&rx, {0, 1}, &t), (std::vector<S>{S::initializing, S::ok}));
}

TEST(E2eReceiver, WrapFifteenToZeroIsGood) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  EXPECT_EQ(feed(&rx, {13, 14, 15, 0, 1}, &t),
            (std::vector<S>{S::initializing, S::initializing, S::ok, S::ok, S::ok}));
  EXPECT_EQ(rx.counters().lost_frames, 0U);
}

TEST(E2eReceiver, DeltaWithinMaxIsAcceptedAndCountsLoss) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  // 15 -> 1 is delta 2 across the wrap: one frame lost but accepted.
  EXPECT_EQ(feed(&rx, {13, 14, 15, 1, 2}, &t),
            (std::vector<S>{S::initializing, S::initializing, S::ok, S::ok, S::ok}));
  EXPECT_EQ(rx.counters().lost_frames, 1U);
}

TEST(E2eReceiver, RepeatedCounterToleratedTwiceWhileValid) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  // Two repeats (max_errors_while_valid = 2) are discarded but keep the message valid.
  EXPECT_EQ(feed(&rx, {0, 1, 2, 2, 2, 3, 4, 5}, &t),
            (std::vector<S>{S::initializing, S::initializing, S::ok, S::counter_repeated,
                            S::counter_repeated, S::ok, S::ok, S::ok}));
  EXPECT_EQ(rx.counters().counter_repeated, 2U);
}

TEST(E2eReceiver, StuckCounterInvalidatesUntilRecovered) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  // A third repeat in a row: a stuck sender, invalid. Repeats bring no new data, so by
  // counter 3 the timeout has also passed: 3 is a first frame again, 4 and 5 re-validate.
  EXPECT_EQ(feed(&rx, {0, 1, 2, 2, 2, 2, 3, 4, 5}, &t),
            (std::vector<S>{S::initializing, S::initializing, S::ok, S::counter_repeated,
                            S::counter_repeated, S::counter_repeated, S::initializing,
                            S::initializing, S::ok}));
  EXPECT_EQ(rx.counters().counter_repeated, 3U);
}

TEST(E2eReceiver, JumpResynchronisesOnNewCounter) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  // 2 -> 6 is delta 4 > 2: jump; 6 becomes the reference, 7 and 8 make it valid again.
  EXPECT_EQ(feed(&rx, {0, 1, 2, 6, 7, 8}, &t),
            (std::vector<S>{S::initializing, S::initializing, S::ok, S::counter_jump,
                            S::initializing, S::ok}));
  EXPECT_EQ(rx.counters().counter_jump, 1U);
  EXPECT_EQ(rx.counters().lost_frames, 3U);
}

TEST(E2eReceiver, DeltaFifteenIsAJumpNotAStepBack) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  EXPECT_EQ(feed(&rx, {5, 6, 7, 6}, &t),
            (std::vector<S>{S::initializing, S::initializing, S::ok, S::counter_jump}));
}

TEST(E2eReceiver, CrcErrorKeepsReference) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  EXPECT_EQ(feed(&rx, {0, 1, 2}, &t), (std::vector<S>{S::initializing, S::initializing, S::ok}));
  CanFrame corrupt = protected_frame(3);
  corrupt.data[3] ^= 0x10U;
  EXPECT_EQ(rx.on_frame(corrupt, t), S::crc_error);
  EXPECT_TRUE(rx.valid());  // one corrupted frame is discarded, the signal stays valid
  t += kCycleUs;
  // 4 is delta 2 from the last good counter 2: accepted.
  EXPECT_EQ(feed(&rx, {4, 5}, &t), (std::vector<S>{S::ok, S::ok}));
  EXPECT_EQ(rx.counters().crc_error, 1U);
  // Three corrupted frames in a row invalidate; two good frames re-validate.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(rx.on_frame(corrupt, t), S::crc_error);
  EXPECT_FALSE(rx.valid());
  EXPECT_EQ(feed(&rx, {6, 7}, &t), (std::vector<S>{S::initializing, S::ok}));
}

TEST(E2eReceiver, ErrorsBeforeValidityAreNotTolerated) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  EXPECT_EQ(feed(&rx, {0, 1}, &t), (std::vector<S>{S::initializing, S::initializing}));
  CanFrame corrupt = protected_frame(2);
  corrupt.data[3] ^= 0x10U;
  EXPECT_EQ(rx.on_frame(corrupt, t), S::crc_error);
  // good_run restarted: counter 2 and 3 are needed again.
  EXPECT_EQ(feed(&rx, {2, 3}, &t), (std::vector<S>{S::initializing, S::ok}));
}

TEST(E2eReceiver, FrameOfOtherDataIdIsCrcError) {
  E2eReceiver rx(test_config());
  EXPECT_EQ(rx.on_frame(protected_frame(0, kDataId + 1U), 0), S::crc_error);
  EXPECT_EQ(rx.on_frame(protected_frame(0, 0x2103), 0), S::crc_error);  // swapped bytes
}

TEST(E2eReceiver, WrongLengthRemoteAndErrorFrames) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  feed(&rx, {0, 1, 2}, &t);
  CanFrame longer = make_frame({0, 0, 0xAB, 0xCD, 0xEF});
  ASSERT_EQ(e2e_protect(&longer, kDataId, 3), E2eProtectStatus::ok);
  EXPECT_EQ(rx.on_frame(longer, t), S::wrong_length);
  CanFrame remote = protected_frame(3);
  remote.remote = true;
  EXPECT_EQ(rx.on_frame(remote, t), S::wrong_length);
  CanFrame error = protected_frame(3);
  error.error = true;
  EXPECT_EQ(rx.on_frame(error, t), S::wrong_length);
  EXPECT_EQ(rx.counters().wrong_length, 3U);
  EXPECT_FALSE(rx.valid());
  EXPECT_EQ(feed(&rx, {3, 4}, &t), (std::vector<S>{S::initializing, S::ok}));
}

TEST(E2eReceiver, PollTimeoutAndRecoveryLikeStartup) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  feed(&rx, {0, 1, 2}, &t);                // last frame at 20 ms
  EXPECT_EQ(rx.poll(50'000), S::ok);       // exactly 30 ms: not yet
  EXPECT_EQ(rx.poll(50'001), S::timeout);  // more than 30 ms
  EXPECT_EQ(rx.poll(60'000), S::timeout);
  EXPECT_FALSE(rx.valid());
  EXPECT_EQ(rx.counters().timeout, 1U);  // one episode, not one per poll
  // The reference was dropped: counter 9 is not a jump but a new first frame.
  t = 70'000;
  EXPECT_EQ(feed(&rx, {9, 10, 11}, &t), (std::vector<S>{S::initializing, S::initializing, S::ok}));
  EXPECT_EQ(rx.poll(t), S::ok);
  EXPECT_EQ(rx.counters().counter_jump, 0U);
  EXPECT_EQ(rx.counters().timeout, 1U);
}

TEST(E2eReceiver, PollBeforeAnyFrameStartsTheClock) {
  E2eReceiver rx(test_config());
  EXPECT_EQ(rx.poll(1'000'000), S::initializing);
  EXPECT_EQ(rx.poll(1'030'000), S::initializing);
  EXPECT_EQ(rx.poll(1'030'001), S::timeout);
}

TEST(E2eReceiver, GapDetectedByFrameWithoutPoll) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  feed(&rx, {0, 1, 2}, &t);  // last at 20 ms
  // Next frame 100 ms later with counter 3 (delta 1): the gap still counts as a timeout.
  EXPECT_EQ(rx.on_frame(protected_frame(3), 120'000), S::initializing);
  EXPECT_EQ(rx.counters().timeout, 1U);
  EXPECT_EQ(rx.poll(120'000), S::initializing);
}

TEST(E2eReceiver, RepeatedFramesDoNotKeepMessageAlive) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  feed(&rx, {0, 1, 2}, &t);  // last new data at 20 ms
  EXPECT_EQ(rx.on_frame(protected_frame(2), 30'000), S::counter_repeated);
  EXPECT_EQ(rx.on_frame(protected_frame(2), 45'000), S::counter_repeated);
  EXPECT_EQ(rx.poll(50'001), S::timeout);
}

TEST(E2eReceiver, ClockSteppingBackDoesNotTimeOut) {
  E2eReceiver rx(test_config());
  std::int64_t t = 1'000'000;
  feed(&rx, {0, 1, 2}, &t);
  EXPECT_EQ(rx.poll(0), S::ok);
  EXPECT_EQ(rx.poll(INT64_MIN), S::ok);
}

TEST(E2eReceiver, ExtremeTimestampsDoNotOverflow) {
  E2eReceiver rx(test_config());
  EXPECT_EQ(rx.poll(INT64_MIN), S::initializing);
  EXPECT_EQ(rx.poll(INT64_MAX), S::timeout);
}

TEST(E2eReceiver, InvalidConfigIsReportedNotEvaluated) {
  const auto bad = [](auto mutate) {
    E2eConfig c = test_config();
    mutate(&c);
    return E2eReceiver(c);
  };
  const CanFrame f = protected_frame(0);
  EXPECT_EQ(bad([](E2eConfig* c) { c->length = 1; }).on_frame(f, 0), S::config_error);
  EXPECT_EQ(bad([](E2eConfig* c) { c->length = 65; }).on_frame(f, 0), S::config_error);
  EXPECT_EQ(bad([](E2eConfig* c) { c->max_delta_counter = 0; }).on_frame(f, 0), S::config_error);
  EXPECT_EQ(bad([](E2eConfig* c) { c->max_delta_counter = 15; }).poll(0), S::config_error);
  EXPECT_EQ(bad([](E2eConfig* c) { c->min_ok_frames = 0; }).poll(0), S::config_error);
  EXPECT_EQ(bad([](E2eConfig* c) { c->timeout_us = 0; }).poll(0), S::config_error);
  EXPECT_EQ(bad([](E2eConfig* c) { c->max_delta_counter = 14; }).poll(0), S::initializing);
}

TEST(E2eReceiver, ResetReturnsToStartupButKeepsCounters) {
  E2eReceiver rx(test_config());
  std::int64_t t = 0;
  feed(&rx, {0, 1, 2}, &t);
  rx.reset();
  EXPECT_FALSE(rx.valid());
  EXPECT_EQ(feed(&rx, {8, 9, 10}, &t), (std::vector<S>{S::initializing, S::initializing, S::ok}));
  EXPECT_EQ(rx.counters().ok, 2U);
}

// Every frame of a long, clean, wrapping stream is ok after start-up (no false positives).
TEST(E2eReceiver, LongCleanStreamAllOk) {
  E2eReceiver rx(test_config());
  E2eSender tx(kDataId);
  std::int64_t t = 0;
  int ok = 0;
  for (int i = 0; i < 1000; ++i) {
    CanFrame f = make_frame({0, 0, static_cast<std::uint8_t>(i), 0x5A});
    ASSERT_EQ(tx.protect(&f), E2eProtectStatus::ok);
    if (rx.on_frame(f, t) == S::ok) ++ok;
    t += kCycleUs;
  }
  EXPECT_EQ(ok, 998);
  EXPECT_EQ(rx.counters().crc_error + rx.counters().counter_jump + rx.counters().timeout, 0U);
}

}  // namespace
