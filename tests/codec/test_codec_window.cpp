// The 32-bit window path of extract_raw() / insert_raw() (fields inside 4 consecutive bytes)
// against the general chunk loops, over every layout; and the bus signals of dbc/sideslip.dbc
// decoded and encoded over their whole raw range, with descriptors folded at compile time (as
// the inlined generated code uses them) and read at run time, against hand-derived raw values.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <utility>

#include "sideslip/hal/signal_codec.hpp"

namespace hal = sideslip::hal;
using hal::ByteOrder;
using hal::SignalStatus;

namespace {

struct Rng {  // splitmix64
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
};

// *windowed: how many fitting layouts took the window path.
void compare_paths(ByteOrder order, unsigned payload, unsigned* windowed) {
  Rng rng{0xA11CE000U + payload + static_cast<unsigned>(order)};
  *windowed = 0;
  for (unsigned start = 0; start < payload * 8U; ++start) {
    for (unsigned len = 1; len <= 64U; ++len) {
      const hal::SignalLayout l{static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(len),
                                order, false};
      hal::codec_detail::Window32 w{};
      const bool fits = hal::layout_fits(l, payload);
      if (fits && hal::codec_detail::window32(l, &w)) ++*windowed;
      for (int trial = 0; trial < 4; ++trial) {
        std::uint8_t background[hal::kCanFdMaxPayload];
        for (unsigned i = 0; i < payload; ++i) {
          background[i] = static_cast<std::uint8_t>(rng.next());
        }
        std::uint64_t fast = 1;
        std::uint64_t chunked = 2;
        ASSERT_EQ(hal::extract_raw(background, payload, l, &fast),
                  hal::codec_detail::extract_raw_chunked(background, payload, l, &chunked));
        if (fits) {
          ASSERT_EQ(fast, chunked) << start << "|" << len;
        }
        const std::uint64_t value = rng.next();  // bits above the length must be ignored
        std::uint8_t a[hal::kCanFdMaxPayload];
        std::uint8_t b[hal::kCanFdMaxPayload];
        std::memcpy(a, background, payload);
        std::memcpy(b, background, payload);
        ASSERT_EQ(hal::insert_raw(a, payload, l, value),
                  hal::codec_detail::insert_raw_chunked(b, payload, l, value));
        ASSERT_EQ(std::memcmp(a, b, payload), 0) << start << "|" << len;
      }
    }
  }
}

// Window layouts of an 8-byte payload, counted by hand: start bit 8*byte + offset takes the
// window for lengths up to min(32 - offset, bits left). Bytes 0..4: sum over offsets of
// (32 - offset) = 228 each; byte 5: 164, byte 6: 100, byte 7: 36. 5*228 + 300 = 1440, and the
// Motorola sawtooth has the same count by symmetry.
constexpr unsigned kCanWindowLayouts = 1440U;

TEST(CodecWindow, IntelCanEqualsChunked) {
  unsigned windowed = 0;
  compare_paths(ByteOrder::kLittleEndian, 8, &windowed);
  EXPECT_EQ(windowed, kCanWindowLayouts);
}
TEST(CodecWindow, MotorolaCanEqualsChunked) {
  unsigned windowed = 0;
  compare_paths(ByteOrder::kBigEndian, 8, &windowed);
  EXPECT_EQ(windowed, kCanWindowLayouts);
}
TEST(CodecWindow, IntelCanFdEqualsChunked) {
  // 64 bytes: bytes 0..60 leave room for the whole 32 - offset window (228 each); the last
  // three bytes are bounded by the payload end as in the 8-byte case (164 + 100 + 36).
  unsigned windowed = 0;
  compare_paths(ByteOrder::kLittleEndian, 64, &windowed);
  EXPECT_EQ(windowed, 61U * 228U + 164U + 100U + 36U);
}
TEST(CodecWindow, MotorolaCanFdEqualsChunked) {
  unsigned windowed = 0;
  compare_paths(ByteOrder::kBigEndian, 64, &windowed);
  EXPECT_EQ(windowed, 61U * 228U + 164U + 100U + 36U);
}

TEST(CodecWindow, HandComputedWindows) {
  hal::codec_detail::Window32 w{};
  // Intel 16|16: bytes 2..3, no shift.
  ASSERT_TRUE(hal::codec_detail::window32({16, 16, ByteOrder::kLittleEndian, false}, &w));
  EXPECT_EQ(w.first_byte, 2U);
  EXPECT_EQ(w.bytes, 2U);
  EXPECT_EQ(w.shift, 0U);
  // Motorola 23|16 (MSB = bit 7 of byte 2): bytes 2..3, no shift.
  ASSERT_TRUE(hal::codec_detail::window32({23, 16, ByteOrder::kBigEndian, false}, &w));
  EXPECT_EQ(w.first_byte, 2U);
  EXPECT_EQ(w.bytes, 2U);
  EXPECT_EQ(w.shift, 0U);
  // Motorola 13|2 (bits 5..4 of byte 1): one byte, shift 4.
  ASSERT_TRUE(hal::codec_detail::window32({13, 2, ByteOrder::kBigEndian, false}, &w));
  EXPECT_EQ(w.first_byte, 1U);
  EXPECT_EQ(w.bytes, 1U);
  EXPECT_EQ(w.shift, 4U);
  // Intel 48|12: bytes 6..7.
  ASSERT_TRUE(hal::codec_detail::window32({48, 12, ByteOrder::kLittleEndian, false}, &w));
  EXPECT_EQ(w.first_byte, 6U);
  EXPECT_EQ(w.bytes, 2U);
  // Offset 7 + 26 bits spans 5 bytes: the chunk loops take it.
  EXPECT_FALSE(hal::codec_detail::window32({7, 26, ByteOrder::kLittleEndian, false}, &w));
  EXPECT_TRUE(hal::codec_detail::window32({0, 32, ByteOrder::kLittleEndian, false}, &w));
  EXPECT_FALSE(hal::codec_detail::window32({1, 32, ByteOrder::kLittleEndian, false}, &w));
}

// ---- the DBC's scaled signals over their whole raw range ----
// Same arguments as the generated descriptors (tests/dbc checks those against the DBC).
struct BusSignal {
  hal::SignalDescriptor d;
  std::int32_t raw_min;  // hand-derived from the DBC [min|max] and factor
  std::int32_t raw_max;
};
constexpr BusSignal kBusSignals[] = {
    {hal::make_signal("YawRate", {16U, 16U, ByteOrder::kLittleEndian, true}, 0.01, 0.0, -327.67,
                      327.67, true, -32768LL),
     -32767, 32767},
    {hal::make_signal("LateralAccel", {23U, 16U, ByteOrder::kBigEndian, true}, 0.01, 0.0, -50.0,
                      50.0, true, -32768LL),
     -5000, 5000},
    {hal::make_signal("SteeringAngle", {16U, 16U, ByteOrder::kLittleEndian, true}, 0.1, 0.0, -780.0,
                      780.0, true, -32768LL),
     -7800, 7800},
    {hal::make_signal("VehicleSpeed", {23U, 16U, ByteOrder::kBigEndian, false}, 0.01, 0.0, 0.0,
                      300.0, true, 65535LL),
     0, 30000},
    {hal::make_signal("SideslipAngle", {16U, 16U, ByteOrder::kLittleEndian, true}, 0.001, 0.0,
                      -30.0, 30.0, true, -32768LL),
     -30000, 30000},
    {hal::make_signal("EstimatedYawRate", {32U, 16U, ByteOrder::kLittleEndian, true}, 0.01, 0.0,
                      -327.67, 327.67, true, -32768LL),
     -32767, 32767},
    {hal::make_signal("SideslipAngleSigma", {48U, 12U, ByteOrder::kLittleEndian, false}, 0.002, 0.0,
                      0.0, 8.188, true, 4095LL),
     0, 4094},
};
constexpr std::size_t kBusSignalCount = sizeof(kBusSignals) / sizeof(kBusSignals[0]);

// The raw field of signal i written byte by byte, by hand: Intel LSB byte first, Motorola MSB
// byte first (every bus signal here starts on a byte boundary: Intel bit 0 / Motorola bit 7).
void put_raw(const hal::SignalLayout& l, std::uint32_t bits, std::uint8_t* d) {
  if (l.byte_order == ByteOrder::kLittleEndian) {
    const unsigned first = l.start_bit / 8U;
    d[first] = static_cast<std::uint8_t>(bits);
    d[first + 1U] =
        static_cast<std::uint8_t>((d[first + 1U] & ~((1U << (l.length - 8U)) - 1U)) | (bits >> 8U));
  } else {
    const unsigned first = l.start_bit / 8U;
    d[first] = static_cast<std::uint8_t>(bits >> 8U);
    d[first + 1U] = static_cast<std::uint8_t>(bits);
  }
}

template <std::size_t I>
void exhaustive_signal(std::size_t runtime_index) {
  constexpr BusSignal kSig = kBusSignals[I];  // folded at compile time once inlined
  const BusSignal& run = kBusSignals[runtime_index];
  const hal::SignalLayout& l = kSig.d.layout;
  const std::uint32_t count = 1U << l.length;
  for (std::uint32_t bits = 0; bits < count; ++bits) {
    std::uint8_t frame[8];
    std::memset(frame, 0xA5, sizeof(frame));  // neighbours must survive
    put_raw(l, bits, frame);
    const std::int32_t raw =
        l.is_signed && (bits & (1U << (l.length - 1U))) != 0U
            ? static_cast<std::int32_t>(bits) - static_cast<std::int32_t>(count)
            : static_cast<std::int32_t>(bits);
    const float expect = static_cast<float>(raw) * kSig.d.factor_f + kSig.d.offset_f;
    const SignalStatus expect_status =
        raw == static_cast<std::int32_t>(kSig.d.invalid_raw) ? SignalStatus::kInvalid
        : (raw < kSig.raw_min || raw > kSig.raw_max)         ? SignalStatus::kOutOfRange
                                                             : SignalStatus::kOk;
    float folded = -1.0F;
    float runtime = -2.0F;
    ASSERT_EQ(hal::decode_signal(kSig.d, frame, 8, &folded), expect_status) << kSig.d.name << bits;
    ASSERT_EQ(hal::decode_signal(run.d, frame, 8, &runtime), expect_status) << kSig.d.name << bits;
    ASSERT_EQ(std::memcmp(&folded, &expect, sizeof(float)), 0) << kSig.d.name << " " << bits;
    ASSERT_EQ(std::memcmp(&runtime, &expect, sizeof(float)), 0) << kSig.d.name << " " << bits;
    // Encoding the decoded value of an in-range raw gives the same bytes back (both paths).
    if (expect_status != SignalStatus::kOk) continue;
    std::uint8_t enc_folded[8];
    std::uint8_t enc_runtime[8];
    std::memset(enc_folded, 0xA5, sizeof(enc_folded));
    std::memset(enc_runtime, 0xA5, sizeof(enc_runtime));
    ASSERT_EQ(hal::encode_signal(kSig.d, expect, SignalStatus::kOk, enc_folded, 8),
              SignalStatus::kOk);
    ASSERT_EQ(hal::encode_signal(run.d, expect, SignalStatus::kOk, enc_runtime, 8),
              SignalStatus::kOk);
    ASSERT_EQ(std::memcmp(enc_folded, frame, 8), 0) << kSig.d.name << " " << bits;
    ASSERT_EQ(std::memcmp(enc_runtime, frame, 8), 0) << kSig.d.name << " " << bits;
  }
}

// Read through a volatile so that the run-time descriptor is not folded.
volatile std::size_t g_index_base = 0;

template <std::size_t... I>
void exhaustive_all(std::index_sequence<I...> /*unused*/) {
  (exhaustive_signal<I>(g_index_base + I), ...);
}

TEST(CodecWindow, BusSignalsOverTheirWholeRawRange) {
  exhaustive_all(std::make_index_sequence<kBusSignalCount>{});
}

// Encoding between two raw steps: ties away from zero, and the range / invalid clamps, the same
// with a folded and a run-time descriptor (hand-computed: SideslipAngle, 0.001 deg per bit).
TEST(CodecWindow, EncodeRoundingAndClampsFoldedAndRuntime) {
  constexpr hal::SignalDescriptor kBeta = kBusSignals[4].d;
  const hal::SignalDescriptor& beta = kBusSignals[g_index_base + 4U].d;
  struct Case {
    float deg;
    std::uint16_t raw;
    SignalStatus status;
  };
  const Case cases[] = {
      {0.0014F, 1U, SignalStatus::kOk},
      {-0.0016F, static_cast<std::uint16_t>(-2), SignalStatus::kOk},
      {29.9996F, 30000U, SignalStatus::kOk},
      {45.0F, 30000U, SignalStatus::kSaturated},
      {-1e9F, static_cast<std::uint16_t>(-30000), SignalStatus::kSaturated},
  };
  for (const Case& c : cases) {
    std::uint8_t a[8] = {};
    std::uint8_t b[8] = {};
    EXPECT_EQ(hal::encode_signal(kBeta, c.deg, SignalStatus::kOk, a, 8), c.status) << c.deg;
    EXPECT_EQ(hal::encode_signal(beta, c.deg, SignalStatus::kOk, b, 8), c.status) << c.deg;
    EXPECT_EQ(a[2] | (a[3] << 8U), c.raw) << c.deg;
    EXPECT_EQ(std::memcmp(a, b, 8), 0) << c.deg;
  }
}

}  // namespace

// ---- decode_frame_signal / decode_frame_integer (FrameWindow) against the pointer codec ----
// The run-time input map decodes through each descriptor's FrameWindow (firmware/car_bus.hpp);
// it must give decode_signal()'s and decode_integer()'s status and bits for every layout, every
// payload length, and whatever the frame holds past its length.

TEST(CodecFrameWindow, HandComputedWindows) {
  // Intel 16|16: bytes 2..3; 4 bytes needed; the word from byte 2 is not shifted.
  hal::FrameWindow w = hal::frame_window({16, 16, ByteOrder::kLittleEndian, false});
  EXPECT_EQ(w.needed_bytes, 4U);
  EXPECT_TRUE(w.word32);
  EXPECT_EQ(w.first_byte, 2U);
  EXPECT_EQ(w.shift, 0U);
  // Motorola 23|16 (MSB = bit 7 of byte 2): the field is the top half of the word from byte 2.
  w = hal::frame_window({23, 16, ByteOrder::kBigEndian, false});
  EXPECT_EQ(w.needed_bytes, 4U);
  EXPECT_EQ(w.first_byte, 2U);
  EXPECT_EQ(w.shift, 16U);
  // Motorola 13|2 (bits 5..4 of byte 1): 32 - 2 (offset from the MSB) - 2 = 28.
  w = hal::frame_window({13, 2, ByteOrder::kBigEndian, false});
  EXPECT_EQ(w.needed_bytes, 2U);
  EXPECT_EQ(w.first_byte, 1U);
  EXPECT_EQ(w.shift, 28U);
  // Intel 7|26 spans 5 bytes: no 32-bit word, but 5 bytes needed.
  w = hal::frame_window({7, 26, ByteOrder::kLittleEndian, false});
  EXPECT_FALSE(w.word32);
  EXPECT_EQ(w.needed_bytes, 5U);
  // Intel 480|32 (bytes 60..63): the last word of a CAN FD payload.
  w = hal::frame_window({480, 32, ByteOrder::kLittleEndian, false});
  EXPECT_TRUE(w.word32);
  EXPECT_EQ(w.first_byte, 60U);
  EXPECT_EQ(w.needed_bytes, 64U);
  // Intel 500|12 (bytes 62..63): a word from byte 62 would leave CanFrame::data.
  w = hal::frame_window({500, 12, ByteOrder::kLittleEndian, false});
  EXPECT_FALSE(w.word32);
  EXPECT_EQ(w.needed_bytes, 64U);
  // Invalid: no bits, more than 64, past any payload.
  EXPECT_EQ(hal::frame_window({0, 0, ByteOrder::kLittleEndian, false}).needed_bytes, 0xFFU);
  EXPECT_EQ(hal::frame_window({0, 65, ByteOrder::kLittleEndian, false}).needed_bytes, 0xFFU);
  EXPECT_EQ(hal::frame_window({510, 8, ByteOrder::kLittleEndian, false}).needed_bytes, 0xFFU);
  // make_signal derives it.
  EXPECT_EQ(kBusSignals[1].d.window.shift, 16U);
  EXPECT_EQ(kBusSignals[6].d.window.needed_bytes, 8U);
}

namespace {

void compare_frame_paths(ByteOrder order, bool is_signed, std::uint64_t seed) {
  Rng rng{seed};
  constexpr std::uint8_t kLens[] = {0, 1, 3, 7, 8, 12, 32, 48, 63, 64};
  unsigned compared_ok = 0;
  for (unsigned start = 0; start < 8U * hal::kCanFdMaxPayload; ++start) {
    for (unsigned length = 0; length <= 65U; ++length) {
      const hal::SignalLayout l{static_cast<std::uint16_t>(start),
                                static_cast<std::uint8_t>(length), order, is_signed};
      // Scaling, range and invalid value drawn at random: the frame path must classify alike.
      const double factor = (rng.next() % 2U == 0U) ? 0.01 : -0.5;
      const double offset = static_cast<double>(rng.next() % 200U) - 100.0;
      const double lo = static_cast<double>(rng.next() % 1000U) - 500.0;
      const hal::SignalDescriptor d =
          hal::make_signal("s", l, factor, offset, lo, lo + 300.0, rng.next() % 2U == 0U,
                           static_cast<std::int64_t>(rng.next() % 8U));
      for (std::uint8_t len : kLens) {
        hal::CanFrame f;
        f.len = len;
        f.fd = len > 8U;
        for (std::uint8_t& b : f.data) b = static_cast<std::uint8_t>(rng.next());  // also past len
        double v_ptr = -1.0;
        double v_frame = -2.0;
        const SignalStatus s_ptr = hal::decode_signal(d, f.data, len, &v_ptr);
        const SignalStatus s_frame = hal::decode_frame_signal(d, f, &v_frame);
        ASSERT_EQ(s_frame, s_ptr) << start << "|" << length << " len " << int{len};
        std::int64_t i_ptr = -1;
        std::int64_t i_frame = -2;
        ASSERT_EQ(hal::decode_frame_integer(d, f, &i_frame),
                  hal::decode_integer(d, f.data, len, &i_ptr));
        if (s_ptr == SignalStatus::kLayoutError) continue;
        ASSERT_EQ(std::memcmp(&v_frame, &v_ptr, sizeof(double)), 0) << start << "|" << length;
        ASSERT_EQ(i_frame, i_ptr) << start << "|" << length;
        ++compared_ok;
      }
    }
  }
  // Layouts that fit some of the lengths above: not a vacuous comparison.
  EXPECT_GT(compared_ok, 100000U);
}

}  // namespace

TEST(CodecFrameWindow, IntelUnsignedEqualsPointerCodec) {
  compare_frame_paths(ByteOrder::kLittleEndian, false, 0xF00D0001U);
}
TEST(CodecFrameWindow, IntelSignedEqualsPointerCodec) {
  compare_frame_paths(ByteOrder::kLittleEndian, true, 0xF00D0002U);
}
TEST(CodecFrameWindow, MotorolaUnsignedEqualsPointerCodec) {
  compare_frame_paths(ByteOrder::kBigEndian, false, 0xF00D0003U);
}
TEST(CodecFrameWindow, MotorolaSignedEqualsPointerCodec) {
  compare_frame_paths(ByteOrder::kBigEndian, true, 0xF00D0004U);
}
