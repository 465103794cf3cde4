// Instantiates every generated decoder/encoder in float and double in a translation unit built
// with -fno-exceptions -fno-rtti, proving the ECU-side code needs neither.
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/hal/bus_units.hpp"

namespace sideslip::bus::check {

template <typename Scalar>
int round_trip_all(const hal::CanFrame& in, hal::CanFrame* out) {
  int ok = 0;
  for_each_message([&](auto message) {
    using M = decltype(message);
    typename M::template Values<Scalar> v{};
    if (M::decode(in, &v) == hal::DecodeStatus::kOk &&
        M::encode(v, out) == hal::EncodeStatus::kOk) {
      ++ok;
    }
  });
  return ok;
}

int round_trip_all_float(const hal::CanFrame& in, hal::CanFrame* out) {
  return round_trip_all<float>(in, out) + static_cast<int>(hal::kph_to_mps(1.0F));
}
int round_trip_all_double(const hal::CanFrame& in, hal::CanFrame* out) {
  return round_trip_all<double>(in, out) + static_cast<int>(hal::degps_to_radps(1.0));
}

}  // namespace sideslip::bus::check
