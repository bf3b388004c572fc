#!/usr/bin/env python3
"""Reference matrices for ATI .cal files, computed the way ATI's ATIDAQ C
library builds them (ftconfig.c: createCalibration, ResetDefaults →
GetMatrix, TTM, ForceConv/TorqueConv/DistConv/AngleConv; ftrt.c: TempComp,
RTBias, RTConvertToFT), independently of samara's C++: the standard
library's XML reader, ATIDAQ's own unit constants, double precision.

    test/drivers/ati/daq/atidaq_reference.py > test/drivers/ati/daq/atidaq_reference.json
    test/drivers/ati/daq/atidaq_reference.py --user-axis datasets/cal/FT99999.cal

The first writes the expectations the tests compare `samara cal` with; the
second prints the UserAxis rows a CalFileVersion 1.1 file carries (ATIDAQ's
matrix in the file's units, five decimals, as ATI prints them).

One deliberate difference from ATIDAQ: rows are placed by their Name
(ATIDAQ takes them in file order and its TTM assumes Fx..Tz), so a file
listing its Axis rows out of order still gets the right matrix.
"""
import json
import math
import re
import sys
import xml.etree.ElementTree as ET

# ftconfig.c: each unit per lbf, per lbf-in, per inch, per degree.
FORCE_CONV = {"lb": 1.0, "lbf": 1.0, "klb": 0.001, "klbf": 0.001, "N": 4.44822161526,
              "kN": 0.00444822161526, "kg": 0.45359237, "g": 453.59237}
TORQUE_CONV = {"in-lb": 1.0, "in-lbf": 1.0, "lb-in": 1.0, "lbf-in": 1.0,
               "ft-lb": 0.08333333333, "lb-ft": 0.08333333333, "ft-lbf": 0.08333333333,
               "lbf-ft": 0.08333333333, "N-m": 0.112984829028, "Nm": 0.112984829028,
               "N-mm": 112.984829028, "Nmm": 112.984829028, "kg-cm": 1.1521246198,
               "kgcm": 1.1521246198, "kN-m": 0.000112984829028, "kNm": 0.000112984829028}
DIST_CONV = {"in": 1.0, "m": 0.0254, "cm": 2.54, "mm": 25.4, "ft": 0.08333333333}
ANGLE_CONV = {"deg": 1.0, "degrees": 1.0, "degree": 1.0, "rad": math.pi / 180,
              "radians": math.pi / 180, "radian": math.pi / 180}
AXES = ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"]

FILES = ["datasets/cal/FT10001.cal", "datasets/cal/FT10002.cal", "datasets/cal/FT99999.cal",
         "test/drivers/ati/daq/fixtures/FT10003-rotated.cal"]
# Bias-free gauge volts for the --volts checks.
VOLTS = [0.1, -0.2, 0.3, -0.05, 0.15, 0.25]


def numbers(text):
    return [float(x) for x in text.split()]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))]
            for i in range(len(a))]


def ttm(tt, dist_units, angle_units, force_units, torque_units):
    """ATIDAQ's TTM: the 6x6 tool-transform matrix in the file's units."""
    dc = TORQUE_CONV[torque_units] / (FORCE_CONV[force_units] * DIST_CONV[dist_units])
    ac = 1.0 / ANGLE_CONV[angle_units]
    sx, cx = math.sin(math.pi / 180 * tt[3] * ac), math.cos(math.pi / 180 * tt[3] * ac)
    sy, cy = math.sin(math.pi / 180 * tt[4] * ac), math.cos(math.pi / 180 * tt[4] * ac)
    sz, cz = math.sin(math.pi / 180 * tt[5] * ac), math.cos(math.pi / 180 * tt[5] * ac)
    dx, dy, dz = tt[0] * dc, tt[1] * dc, tt[2] * dc
    r = [[cy * cz, sx * sy * cz + cx * sz, sx * sz - cx * sy * cz],
         [-cy * sz, -sx * sy * sz + cx * cz, sx * cz + cx * sy * sz],
         [sy, -sx * cy, cx * cy]]
    m = [[0.0] * 6 for _ in range(6)]
    for i in range(3):
        for j in range(3):
            m[i][j] = r[i][j]
            m[i + 3][j + 3] = r[i][j]
        # Row i of the torque block: (d x r_i) . F
        m[i + 3][0] = r[i][2] * dy - r[i][1] * dz
        m[i + 3][1] = r[i][0] * dz - r[i][2] * dx
        m[i + 3][2] = r[i][1] * dx - r[i][0] * dy
    return m


def load(path):
    root = ET.parse(path).getroot()
    cal = root.find("Calibration")
    fu, tu, du = cal.get("ForceUnits"), cal.get("TorqueUnits"), cal.get("DistUnits")
    au = cal.get("AngleUnits") or "degrees"
    rows = {}
    for axis in cal.findall("Axis"):
        scale = float(axis.get("scale") or "1")
        rows[axis.get("Name")] = [v / scale for v in numbers(axis.get("values"))]
    basic = [rows[name] for name in AXES]
    bt = cal.find("BasicTransform")
    tt = [float(bt.get(k) or "0") for k in ("Dx", "Dy", "Dz", "Rx", "Ry", "Rz")] if bt is not None \
        else [0.0] * 6
    # GetMatrix: UserTTM (zero user transform: the identity) . BasicTTM . BasicMatrix
    working = matmul(ttm(tt, du, au, fu, tu), basic)
    slopes = {}
    for name in ("BiasSlope", "GainSlope"):
        el = cal.find(name)
        if el is not None:
            slopes[name] = numbers(el.get("values"))
    therm = cal.find("Thermistor")
    return {"working": working, "fu": fu, "tu": tu, "slopes": slopes,
            "thermistor": float(therm.get("value")) if therm is not None else 0.0}


def to_si(c):
    # SetForceUnits("N"), SetTorqueUnits("N-m"): GetMatrix's unit change.
    f = FORCE_CONV["N"] / FORCE_CONV[c["fu"]]
    t = TORQUE_CONV["N-m"] / TORQUE_CONV[c["tu"]]
    return [[v * (f if i < 3 else t) for v in row] for i, row in enumerate(c["working"])]


def temp_comp(c, g, t, i):
    """ftrt.c TempComp."""
    bs = c["slopes"].get("BiasSlope", [0.0] * 6)[i]
    gs = c["slopes"].get("GainSlope", [0.0] * 6)[i]
    return (g + bs * (t - c["thermistor"])) / (1 - gs * (t - c["thermistor"]))


def convert(m, c, volts, therm, bias, bias_therm):
    """RTBias(bias + [bias_therm]) then RTConvertToFT(volts + [therm], tempcomp on)."""
    tc_bias = [temp_comp(c, bias[i], bias_therm, i) for i in range(6)]
    cv = [temp_comp(c, volts[i], therm, i) - tc_bias[i] for i in range(6)]
    return [sum(m[r][k] * cv[k] for k in range(6)) for r in range(6)]


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--user-axis":
        c = load(sys.argv[2])
        for name, row in zip(AXES, c["working"]):
            print(f'<UserAxis Name="{name}" values="' + "".join(f"{v:10.5f}" for v in row) + ' "/>')
        return
    out = {"generated_by": "test/drivers/ati/daq/atidaq_reference.py", "volts": VOLTS, "files": {}}
    for path in FILES:
        c = load(path)
        m = to_si(c)
        entry = {"matrix": m,
                 "wrench": [sum(m[r][k] * VOLTS[k] for k in range(6)) for r in range(6)]}
        if c["slopes"]:
            # A scan 0.35 V above the calibration's thermistor voltage,
            # biased at a scan 0.1 V above it.
            therm, bias_therm = c["thermistor"] + 0.35, c["thermistor"] + 0.1
            bias = [0.012, -0.034, 0.051, 0.007, -0.022, 0.016]
            volts = [b + v for b, v in zip(bias, VOLTS)]
            entry["temperature_compensated"] = {
                "volts": volts, "thermistor_V": therm, "bias_V": bias,
                "bias_thermistor_V": bias_therm,
                "wrench": convert(m, c, volts, therm, bias, bias_therm)}
        out["files"][path] = entry
    # One line per matrix row and per vector; floats round-trip exactly.
    text = json.dumps(out, indent=1)
    text = re.sub(r"\[\s*(-?[0-9][^\[\]{}]*?)\s*\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)
    sys.stdout.write(text + "\n")


if __name__ == "__main__":
    main()
