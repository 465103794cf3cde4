// The firmware's car layout, generated at build time from an input map (docs/input-map.md):
// `sideslip dbc CAR.dbc --inputs MAP.toml --emit-car-layout OUT.hpp` writes the map's
// firmware::CarLayout (firmware/include/sideslip/firmware/car_bus.hpp) as a constexpr value, which
// sideslip-ecu and the bare-metal images compile in when the build names SIDESLIP_CAR_DBC and
// SIDESLIP_CAR_INPUT_MAP. The host's run-time path (load_input_map) builds the same value.
#pragma once

#include <string>

#include "host/input_map.hpp"

namespace sideslip::host {

// The header text: namespace sideslip::car { kLayoutName, kLayout }. `name` becomes kLayoutName.
std::string car_layout_header(const InputMap& map, const std::string& name);

}  // namespace sideslip::host
