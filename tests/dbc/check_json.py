"""Reads `sideslip dbc --json dbc/sideslip.dbc` from stdin and checks it against the issue's
numbers with Python's own JSON parser (independent of the C++ formatter)."""
import json
import sys

d = json.load(sys.stdin)
msgs = {m["name"]: m for m in d["messages"]}
assert sorted(msgs) == ["ESC_LateralAccel", "ESC_VehicleSpeed", "ESC_YawRate",
                        "SAS_SteeringAngle", "SSE_SideslipEstimate"], sorted(msgs)
assert [msgs[n]["cycle_time_ms"] for n in ("ESC_YawRate", "ESC_LateralAccel",
        "SAS_SteeringAngle", "ESC_VehicleSpeed", "SSE_SideslipEstimate")] == [10, 10, 10, 20, 10]
sig = {s["name"]: s for m in d["messages"] for s in m["signals"]}
assert sig["YawRate"]["factor"] == 0.01 and sig["YawRate"]["signed"] is True
assert sig["LateralAccel"]["byte_order"] == "motorola" and sig["LateralAccel"]["start_bit"] == 23
assert sig["SteeringAngle"]["factor"] == 0.1 and sig["SteeringAngle"]["unit"] == "deg"
assert sig["VehicleSpeed"]["factor"] == 0.01 and sig["VehicleSpeed"]["unit"] == "km/h"
assert sig["VehicleDirection"]["values"][1] == {"value": 2, "description": "Reverse"}
assert msgs["ESC_YawRate"]["attributes"]["E2EDataId"] == 2608
assert sig["YawRate"]["attributes"]["GenSigInvalidValue"] == -32768
assert "Layouts" in d["comment"]
print("check_json: ok")
