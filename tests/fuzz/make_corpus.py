#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/<target>/ (committed; rerun
only to change them). Seeds named repro-<F>-* reproduce a finding of issue 13
(see known_findings.cmake); seed-<F>-* exercise one that breaks no invariant
the target checks. The controller's motion seeds replay a Multiple Tasks test
demonstration: pass the build's datasets folder (build/datasets)."""
import math
import os
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
N = 20  # controller::kChannels
NECK_YAW = 16
CARTESIAN = 9  # channels 0..8 are Cartesian [m], the rest postural [rad]


def put(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def packet(seq, t_ns, ch, n=N, reserved=b"\0\0", trailing=b""):
    body = b"PRSC" + bytes([1, n]) + reserved + struct.pack("<Iq", seq, t_ns) + b"".join(struct.pack("<d", c) for c in ch)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF) + trailing


# ---- packet_decoder ----
ch = [0.01 * i for i in range(N)]
put("packet_decoder", "valid", packet(7, 123456789, ch))
put("packet_decoder", "one-channel", packet(1, 5, [1.0], n=1))
put("packet_decoder", "wrong-channel-count", packet(1, 5, ch[:19], n=19))
put("packet_decoder", "truncated", packet(7, 1, ch)[:100])
bad = bytearray(packet(7, 1, ch)); bad[30] ^= 1
put("packet_decoder", "bad-crc", bytes(bad))
put("packet_decoder", "nan-channel", packet(7, 1, ch[:5] + [float("nan")] + ch[6:]))
put("packet_decoder", "dbl-max-channel", packet(7, 1, ch[:5] + [sys.float_info.max] + ch[6:]))
put("packet_decoder", "int64-min-timestamp", packet(7, -2**63, ch))
put("packet_decoder", "repro-F12-reserved-bytes", packet(7, 1, ch, reserved=b"\xff\x01"))
put("packet_decoder", "repro-F12-trailing-bytes", packet(7, 1, ch, trailing=b"\0\0\0\0"))
put("packet_decoder", "bad-magic", b"XRSC" + packet(7, 1, ch)[4:])


# ---- receiver: u16 hold [0.1 ms], u16 future tolerance [0.1 ms], i64 now, events ----
def rx_header(hold=300, tol=500, now=0):
    return struct.pack("<HHq", hold, tol, now)


def rx_step(us10):  # op 0 (even: no drain)
    return bytes([0]) + struct.pack("<H", us10)


def rx_packet_rel(offset_us, seq=None, pattern=2):  # op 2; bit 7: next sequence
    if seq is None:
        return bytes([0x82]) + struct.pack("<i", offset_us) + bytes([pattern])
    return bytes([2]) + struct.pack("<Ii", seq, offset_us) + bytes([pattern])


def rx_packet_abs(t_ns, seq, pattern=2):  # op 3 (odd: drains after)
    return bytes([3]) + struct.pack("<Iq", seq, t_ns) + bytes([pattern])


DRAIN = bytes([5])
stream = rx_header()
for k in range(40):
    stream += rx_packet_rel(-750000 + (k % 3) * 10000, seq=k) if k == 0 else rx_packet_rel(-750000 + (k % 3) * 10000)
    stream += rx_step(1000) + DRAIN + rx_step(1000) + DRAIN
put("receiver", "steady-50hz-reordered", stream)
put("receiver", "repro-F2-int64-min-timestamp", rx_header(hold=0) + rx_packet_abs(-2**63, 1) + rx_step(10) + DRAIN)
put("receiver", "int64-max-now", rx_header(now=2**63 - 1) + rx_packet_rel(0, seq=1) + DRAIN)
jump = rx_header(now=10**12)
for k in range(10):
    jump += rx_packet_rel(-20000, seq=100 + k) + rx_step(2000) + DRAIN
jump += bytes([1]) + struct.pack("<q", 10**12 - 5 * 10**9)  # clock steps back 5 s
for k in range(10):
    jump += rx_packet_rel(-20000) + rx_step(2000) + DRAIN
put("receiver", "seed-F6-clock-step-back", jump)
fut = rx_header() + rx_packet_rel(50000, seq=1) + DRAIN
for k in range(30):
    fut += rx_packet_rel(-20000) + rx_step(2000) + DRAIN
put("receiver", "seed-F6-one-packet-now-plus-50ms", fut)
raw = rx_header() + bytes([4, 60]) + packet(1, 0, ch)[:60] + DRAIN
put("receiver", "raw-truncated-datagram", raw)


# ---- controller: u8 flags, u8 hold [2 ms], u32 t0 [ticks], events ----
def ctl_header(flags=0, hold=0, t0=0):
    return bytes([flags, hold]) + struct.pack("<I", t0)


def ctl_packet(deltas, delay_01ms=0):  # op 4: stamped now - delay
    return bytes([4]) + struct.pack("<H", delay_01ms) + bytes(d & 0xFF for d in deltas)


def ctl_raw_channel(c, v, delay_01ms=0):  # op 5
    return bytes([5]) + struct.pack("<H", delay_01ms) + bytes(N) + bytes([c]) + struct.pack("<d", v)


def ctl_tick_after(us):  # op 2
    return bytes([2]) + struct.pack("<I", us)


TICK = bytes([0])
base = ctl_header()
for k in range(30):
    base += ctl_packet([0] * N) + TICK + TICK
put("controller", "still-operator", base)
for name, c, v in (("seed-F5-neck-yaw-1e200", NECK_YAW, 1e200), ("seed-F5-dbl-max-hand", 6, sys.float_info.max),
                   ("seed-F4-hand-10m-away", 6, 10.0)):
    s = ctl_header()
    for k in range(5):
        s += ctl_packet([0] * N) + TICK + TICK
    s += ctl_raw_channel(c, v)
    for k in range(20):
        s += TICK
    put("controller", name, s)
s = ctl_header(t0=1000)
for k in range(10):
    s += ctl_packet([0] * N) + TICK + TICK
s += bytes([3]) + struct.pack("<q", 1000 * 10**7 - 5 * 10**9) + TICK * 10  # clock steps back 5 s
put("controller", "clock-step-back", s)
s = ctl_header()
for k in range(5):
    s += ctl_packet([0] * N) + TICK + TICK
s += bytes([7]) + struct.pack("<q", -2**63) + TICK * 5
put("controller", "forged-int64-min-timestamp", s)


def motion(datasets, jump_at=None, jump_to=None):
    """A demo's references at 50 Hz (packets every 20 ms, one tick each) as int8 steps."""
    path = os.path.join(datasets, "multiple_tasks", "test", "bottle_table_00.csv")
    rows = [list(map(float, l.split(",")[1:N + 1])) for l in open(path).read().splitlines()[1:]]
    y = list(rows[0])
    out = ctl_header()
    for k, r in enumerate(rows[::2]):
        steps = []
        for c in range(N):
            unit = 0.001 if c < CARTESIAN else 0.01
            d = max(-127, min(127, round((r[c] - y[c]) / unit)))
            y[c] += unit * d
            steps.append(d)
        out += ctl_packet(steps) + ctl_tick_after(20000)
        if jump_at is not None and k == jump_at:
            now = (k + 1) * 20000 * 1000
            out += bytes([3]) + struct.pack("<q", now + jump_to) + TICK * 3
            break
    return out


if len(sys.argv) > 1:
    put("controller", "motion-bottle-table", motion(sys.argv[1]))
    # F1: the robot clock jumps 1.5 x 2^31 ticks forward while predicting, after a link gap.
    put("controller", "repro-F1-clock-jump-2e31-ticks", motion(sys.argv[1], jump_at=170, jump_to=int(1.5 * 2**31) * 10**7))

# ---- qps ----
put("qps", "small-qp", """NAME          SMALL
ROWS
 N  obj
 L  c1
 E  c2
 G  c3
COLUMNS
    x1        obj       1.0        c1        1.0
    x1        c2        1.0
    x2        obj       -2.0       c1        1.0
    x2        c3        1.0
RHS
    rhs       c1        4.0        c2        1.0
    rhs       c3        -1.0       obj       -3.0
RANGES
    rng       c1        2.0
BOUNDS
 UP bnd       x1        10.0
 LO bnd       x2        -5.0
 FR bnd       x1
 MI bnd       x2
QUADOBJ
    x1        x1        2.0
    x1        x2        0.5
    x2        x2        1.0
ENDATA
""")
put("qps", "qmatrix", "NAME Q\nROWS\n N obj\nCOLUMNS\n    a obj 1\n    b obj 1\nQMATRIX\n    a a 1\n    a b 1\n    b a 1\n    b b 2\nENDATA\n")
put("qps", "bad-number", "NAME X\nROWS\n N obj\nCOLUMNS\n    a obj 1e999\nENDATA\n")
put("qps", "unknown-row", "NAME X\nROWS\n N obj\nCOLUMNS\n    a r9 1\nENDATA\n")

# ---- spec ----
spec = open(os.path.join(HERE, "..", "..", "codegen", "promp", "specs", "putaside_box.spec")).read()
put("spec", "putaside-box", spec)
core = "\n".join(l for l in spec.splitlines() if not l.startswith("#"))
put("spec", "repro-F13-sample-rate-1e300", core.replace("sample_rate_hz 60", "sample_rate_hz 1e300").replace("max_observations 90\n", ""))
put("spec", "repro-F13-set-int", core.replace("set putaside_box", "set int"))
put("spec", "seed-F13-horizon-1e7", core.replace("horizon 100", "horizon 10000000"))
put("spec", "alpha-grid-window-header", core + "\nalpha_grid 10 0.1\nonset_window 0.1\nheader 1\n")

# ---- demo_csv (hil/common/demo_csv.cpp) ----
if len(sys.argv) > 1:
    lines = open(os.path.join(sys.argv[1], "multiple_tasks", "test", "bottle_table_00.csv")).read().splitlines()
    put("demo_csv", "three-samples", "\n".join(lines[:4]) + "\n")
    refs = [",".join(l.split(",")[:N + 1]) for l in lines[:4]]
    put("demo_csv", "references-only", "\n".join(refs) + "\n")
    put("demo_csv", "time-not-increasing", "\n".join([lines[0], lines[2], lines[1]]) + "\n")
    put("demo_csv", "nan-value", "\n".join([lines[0], lines[1].replace(",", ",nan,", 1).replace(",nan,", ",", 0)]) + "\n")
    put("demo_csv", "ragged-row", lines[0] + "\n" + lines[1] + ",1\n")

# ---- training_csv: byte 0 = header rows % 3, then the CSV ----
put("training_csv", "no-header", b"\0" + b"0,1,2\n0.1,1.1,2.1\n0.2,1.2,2.2\n")
put("training_csv", "one-header", b"\1" + b"t[s],x[m],y[m]\n0,1,2\n0.1,1.1,2.1\n")
put("training_csv", "ragged", b"\0" + b"0,1,2\n0.1,1.1\n")
put("training_csv", "inf", b"\0" + b"0,inf,2\n")
put("training_csv", "header-width-differs", b"\1" + b"a,b\n0,1,2\n")

# ---- collada ----
MESH = ('<geometry id="g"><mesh><source id="p"><float_array>0 0 0 1 0 0 0 1 0 0 0 1</float_array>'
        '<technique_common><accessor stride="3"/></technique_common></source>'
        '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices></mesh></geometry>')


def dae(scene):
    return ('<?xml version="1.0"?><COLLADA><asset><unit meter="0.001"/></asset><library_geometries>' + MESH +
            '</library_geometries><library_nodes><node id="n1"><instance_geometry url="#g"/></node></library_nodes>'
            '<library_visual_scenes><visual_scene id="s">' + scene + '</visual_scene></library_visual_scenes>'
            '<scene><instance_visual_scene url="#s"/></scene></COLLADA>\n')


put("collada", "transforms", dae('<node><matrix>1 0 0 1 0 1 0 2 0 0 1 3 0 0 0 1</matrix><translate>1 2 3</translate>'
                                 '<rotate>0 0 1 90</rotate><scale>2 2 2</scale><instance_geometry url="#g"/>'
                                 '<node><instance_node url="#n1"/></node></node>'))
put("collada", "no-scene", '<?xml version="1.0"?><COLLADA><library_geometries>' + MESH + '</library_geometries></COLLADA>\n')
put("collada", "missing-id", dae('<node><instance_geometry url="#nothing"/></node>'))
put("collada", "repro-F7-self-instance-node", dae('<node id="loop"><instance_node url="#loop"/></node>'))
put("collada", "repro-F7-mutual-instance-node",
    dae('<node id="a"><instance_node url="#b"/></node><node id="b"><instance_node url="#a"/></node>'))

# ---- urdf (joint table written by the harness; meshes are package://m.dae) ----
def urdf(name='two', mass='1.0', link2='l2', ixx='0.01'):
    return f'''<?xml version="1.0"?>
<robot name="{name}">
  <link name="root_link">
    <inertial><mass value="{mass}"/><origin xyz="0 0 0.1"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><mesh filename="package://m.dae" scale="1 1 1"/></geometry></collision>
  </link>
  <link name="{link2}">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><mesh filename="package://m.dae"/></geometry></collision>
  </link>
  <link name="l3"><inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="root_link"/><child link="{link2}"/><origin xyz="0 0 0.2" rpy="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="f1" type="fixed"><parent link="{link2}"/><child link="l3"/><origin xyz="0.1 0 0"/></joint>
</robot>
'''


put("urdf", "two-links", urdf())
put("urdf", "seed-F8-nan-mass", urdf(mass="nan"))
put("urdf", "seed-F8-nan-ixx", urdf(ixx="nan"))
put("urdf", "seed-F8-negative-mass", urdf(mass="-1"))
put("urdf", "repro-F9-quote-in-robot-name", urdf(name='x&quot;;int injected;//'))
put("urdf", "not-xml", "<robot name='x'><link name='a'>")
