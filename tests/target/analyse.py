#!/usr/bin/env python3
"""Checks what the emulated machine recorded (tests/target/guest.sh): the wire as candump saw
it, byte for byte, and drive-test's report. Prints one line per check and, last,
  target tests=N failed=M estop_median_us=... estop_max_us=...
Exit status 0 when every check passed."""
import argparse
import base64
import gzip
import json
import re
import statistics
import sys

LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-Fa-f]+)#(R?)([0-9A-Fa-f]*)")


class Checks:
    def __init__(self, prefix):
        self.prefix = prefix
        self.n = 0
        self.failed = 0

    def check(self, ok, name, detail=""):
        self.n += 1
        if not ok:
            self.failed += 1
        print(f"{'ok' if ok else 'not ok'} {self.n} - {self.prefix}{name}"
              + (f": {detail}" if detail and not ok else ""))
        return ok


def blocks(console):
    out, name, buf = {}, None, []
    for raw in console.splitlines():
        line = raw.strip()
        m = re.match(r"^===BEGIN (\S+)===$", line)
        if m:
            name, buf = m.group(1), []
            continue
        if name and line == f"===END {name}===":
            data = "".join(buf)
            out[name] = gzip.decompress(base64.b64decode(data)).decode() if data else ""
            name = None
            continue
        if name:
            buf.append(line)
    return out


def frames(log):
    """(t_us, id, data bytes, rtr) for every frame of a candump -L log."""
    out = []
    for line in log.splitlines():
        m = LINE.match(line)
        if not m:
            continue
        t = int(m.group(1)) * 1_000_000 + int(m.group(2))
        out.append((t, int(m.group(4), 16), bytes.fromhex(m.group(6)), m.group(5) == "R"))
    return out


def has(fr, cid, data):
    return any(f[1] == cid and f[2] == data for f in fr)


def first(fr, cid, data, after=0):
    for f in fr:
        if f[0] >= after and f[1] == cid and f[2] == data:
            return f[0]
    return None


def intervals(fr, cid, dlc=None):
    ts = [f[0] for f in fr if f[1] == cid and (dlc is None or len(f[2]) == dlc)]
    return [b - a for a, b in zip(ts, ts[1:])]


def le32(v):
    return v.to_bytes(4, "little")


def check_cia402(c, b, nodes, presses_wanted, gpio):
    wire1 = frames(b.get("wire1", ""))
    wire3 = frames(b.get("wire3", ""))
    c.check(len(wire1) > 1000, "candump recorded the wire", f"{len(wire1)} frames")
    try:
        rep = json.loads(b.get("report", ""))
    except ValueError:
        rep = None
    c.check(rep is not None, "drive-test wrote its report")
    c.check("drive-test exit 0" in b.get("dtlog", ""), "drive-test exited 0",
            b.get("dtlog", "")[-300:])
    host = 0x764  # heartbeat of host node 100
    for n in nodes:
        # Start-up: reset communication, boot-up, device type read, configuration, start.
        t_reset = first(wire1, 0x000, bytes([0x82, n]))
        t_boot = first(wire1, 0x700 + n, b"\x00", after=t_reset or 0)
        c.check(t_reset is not None and t_boot is not None,
                f"node {n}: NMT reset communication 000#82{n:02X} answered by boot-up 7{n:02X}#00")
        dev_rq = bytes([0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0])
        dev_rp = bytes([0x43, 0x00, 0x10, 0x00]) + le32(0x00020192)
        c.check(has(wire1, 0x600 + n, dev_rq) and has(wire1, 0x580 + n, dev_rp),
                f"node {n}: SDO upload 0x1000 (device type) answered 0x00020192 (CiA 402)")
        sdos = [
            (bytes([0x2B, 0x17, 0x10, 0x00]) + le32(100), "0x1017 producer heartbeat 100 ms"),
            (bytes([0x23, 0x16, 0x10, 0x01]) + le32(100 << 16 | 350),
             "0x1016.1 consumer heartbeat: host 100, 350 ms"),
            (bytes([0x2F, 0x60, 0x60, 0x00]) + le32(3), "0x6060 mode 3 (profile velocity)"),
            (bytes([0x23, 0x00, 0x16, 0x01]) + le32(0x60400010), "RPDO1 map 1: controlword"),
            (bytes([0x23, 0x00, 0x16, 0x02]) + le32(0x60FF0020), "RPDO1 map 2: target velocity"),
            (bytes([0x23, 0x00, 0x1A, 0x01]) + le32(0x60410010), "TPDO1 map 1: statusword"),
            (bytes([0x23, 0x00, 0x1A, 0x02]) + le32(0x606C0020), "TPDO1 map 2: velocity actual"),
            (bytes([0x23, 0x00, 0x14, 0x01]) + le32(0x200 + n), f"RPDO1 COB-ID 0x{0x200 + n:03X}"),
        ]
        for req, what in sdos:
            ack = bytes([0x60]) + req[1:4] + b"\x00\x00\x00\x00"
            c.check(has(wire1, 0x600 + n, req) and has(wire1, 0x580 + n, ack),
                    f"node {n}: SDO download {what}, acknowledged")
        t_start = first(wire1, 0x000, bytes([0x01, n]))
        c.check(t_start is not None and (t_boot is None or t_start > t_boot),
                f"node {n}: NMT start 000#01{n:02X} after configuration")
        c.check(has(wire1, 0x700 + n, b"\x05"), f"node {n}: heartbeat 7{n:02X}#05 (operational)")
        enabled = [f for f in wire1 if f[1] == 0x200 + n and len(f[2]) == 6 and f[2][:2] == b"\x0f\x00"
                   and f[2][2:] != b"\x00\x00\x00\x00"]
        c.check(len(enabled) > 10, f"node {n}: RPDO1 enable operation (0x000F) with a target")
        tpdo = [f for f in wire1 if f[1] == 0x180 + n and len(f[2]) == 6 and (f[2][0] & 0x6F) == 0x27]
        c.check(len(tpdo) > 10, f"node {n}: TPDO1 statusword operation enabled")
    hb = intervals(wire1, host, 1)
    med = statistics.median(hb) if hb else 0
    c.check(has(wire1, host, b"\x05") and 70_000 < med < 150_000,
            "host heartbeat 764#05 every 100 ms", f"median {med} us")
    sy = intervals(wire1, 0x080, 0)
    med = statistics.median(sy) if sy else 0
    c.check(12_000 < med < 30_000, "SYNC 080# (DLC 0) at the 50 Hz control rate",
            f"median {med} us")

    qs = bytes([0x02, 0x00, 0, 0, 0, 0])
    latencies = []
    if rep is not None:
        offset = rep["realtime_minus_monotonic_ns"]
        for p in rep.get("estop", []):
            edge = (p["edge_ns"] + offset) / 1000.0
            seen = [first(wire1, 0x200 + n, qs, after=edge - 100) for n in nodes]
            if all(s is not None for s in seen):
                latencies.append(max(seen) - edge)
    med_us = statistics.median(latencies) if latencies else None
    max_us = max(latencies) if latencies else None
    if presses_wanted > 0:
        presses = rep["safety"]["estop_presses"] if rep else 0
        c.check(presses >= presses_wanted, f"{presses_wanted} e-stop presses seen",
                f"{presses}")
        c.check(len(latencies) >= 20,
                "every press: quick stop 20x#0200000000 on all four drives, matched by time",
                f"{len(latencies)} matched")
        c.check(med_us is not None and med_us <= 5000,
                "e-stop edge to the last drive's quick-stop frame: median <= 5 ms",
                f"median {med_us} us")
        c.check(rep is not None and rep["safety"]["estop_edge_hook"],
                "the e-stop runs on the libgpiod edge thread")
        c.check(rep is not None and rep["safety"]["stops"]["e-stop"] >= presses_wanted,
                "each press latched a safe stop", json.dumps(rep["safety"]["stops"]) if rep else "")
    if gpio:
        c.check(rep is not None and rep["safety"]["motor_enable_readback_running"] == 1
                and rep["safety"]["motor_enable_readback_after"] == 0,
                "motor enable (PL061 line 5) set and read back: 1 while running, 0 after",
                json.dumps(rep["safety"]) if rep else "")
    if rep is not None:
        stops = rep["safety"]["stops"]
        c.check(stops["drive heartbeat lost"] >= 1, "frozen drive process: heartbeat loss stop",
                json.dumps(stops))
        c.check(any(f[1] == 0x000 and len(f[2]) == 2 and f[2][0] == 0x02 for f in wire1),
                "the silent drive ordered out of operational (NMT stop 000#02xx)")
        sc = rep["socketcan"]
        c.check(sc["link_down"] >= 2 and sc["reopens"] >= 2,
                "link down and interface deleted: both noticed, socket reopened",
                json.dumps(sc))
        c.check(stops["CAN bus off"] >= 1, "the lost link stopped the robot", json.dumps(stops))
        co = rep.get("canopen", {})
        c.check(co.get("sdo_aborts", 1) == 0 and co.get("malformed", 1) == 0,
                "no SDO aborts, no malformed frames", json.dumps(co))
        c.check(rep["safety"]["enables"] >= 3, "re-enabled after each stop",
                str(rep["safety"]["enables"]))
    if gpio:
        try:
            van = json.loads(b.get("report-vanish", ""))
        except ValueError:
            van = None
        c.check(van is not None and van["safety"]["estop_read_failures"] >= 1
                and van["safety"]["stops"]["e-stop"] >= 1 and van["safety"]["state"] == "safe stop",
                "GPIO chip unbound under a running robot: the unreadable e-stop stops it",
                json.dumps(van["safety"]) if van else b.get("vanishlog", "")[-300:])
    moving = [f for f in wire3 if 0x201 <= f[1] <= 0x204 and len(f[2]) == 6 and f[2][:2] == b"\x0f\x00"
              and f[2][2:] != b"\x00\x00\x00\x00"]
    c.check(len(moving) > 10, "on the re-created interface the drives are driven again",
            f"{len(moving)} frames")
    for n in nodes:
        off = first(wire3, 0x200 + n, bytes(6))
        c.check(off is not None and first(wire3, 0x000, bytes([0x80, n]), after=off) is not None,
                f"node {n}: left without torque (20{n:X}#000000000000) and quiet (000#80{n:02X})")
    return med_us, max_us


def check_odrive(c, b, nodes):
    wire = frames(b.get("wire-odrive", ""))
    try:
        rep = json.loads(b.get("report-odrive", ""))
    except ValueError:
        rep = None
    c.check(rep is not None and "drive-test exit 0" in b.get("odlog", ""),
            "odrive: drive-test ran and exited 0", b.get("odlog", "")[-300:])
    for n in nodes:
        base = n << 5
        c.check(has(wire, base | 0x0B, le32(2) + le32(2)),
                f"odrive node {n}: set_controller_mode velocity / vel ramp "
                f"{base | 0x0B:03X}#0200000002000000")
        c.check(has(wire, base | 0x07, le32(8)),
                f"odrive node {n}: set_axis_state closed loop {base | 0x07:03X}#08000000")
        hb = [f for f in wire if f[1] == base | 0x01 and len(f[2]) == 8 and f[2][4] == 8]
        c.check(len(hb) > 5, f"odrive node {n}: heartbeat in closed-loop control")
        vel = [f for f in wire if f[1] == base | 0x0D and len(f[2]) == 8 and f[2][:4] != b"\x00" * 4]
        c.check(len(vel) > 10, f"odrive node {n}: set_input_vel with a set point")
    if rep is not None:
        c.check(rep["safety"]["stops"]["drive heartbeat lost"] >= 1
                and rep["safety"]["enables"] >= 2,
                "odrive: frozen axes are a heartbeat-loss stop, re-enabled after",
                json.dumps(rep["safety"]))


def check_usbacm(c, b):
    first = b.get("acm1", "")
    f = fields(first, "scip")
    c.check("exit 0" in first and f.get("state") == "streaming",
            "usbacm: the SCIP driver streams from the USB gadget through /dev/ttyACM0", first[-400:])
    c.check(f.get("vendor", "").startswith("Hokuyo") and f.get("ares") == "1440"
            and f.get("amax") == "1080",
            "usbacm: VV and PP answered over USB", first[-400:])
    scans = int(f.get("scans", "0"))
    c.check(scans >= 60, f"usbacm: at least 60 scans in 4 s ({scans})", first[-400:])
    bad = sum(int(f.get(k, "1")) for k in ("bad_checksum", "bad_length", "bad_character", "bad_status"))
    c.check(bad == 0, "usbacm: no corrupt scans over USB", first[-400:])
    second = b.get("acm2", "")
    g = fields(second, "scip")
    c.check("exit 0" in second and g.get("state") == "streaming"
            and int(g.get("link_lost", "0")) >= 1 and int(g.get("connects", "0")) >= 2,
            "usbacm: unplugged and plugged back in, the driver reconnects and streams again",
            second[-400:])
    listing = b.get("usb1", "")
    u = fields(listing, "usb")
    c.check("exit 0" in listing and u.get("device") == "15d1:0000" and u.get("serial") == "H0000001"
            and "/dev/ttyACM0" in u.get("nodes", ""),
            "usbacm: libusb finds the device by ids and serial; sysfs maps it to /dev/ttyACM0",
            listing[-400:])
    bulk = b.get("usb2", "")
    s = fields(bulk, "scip")
    bulk_scans = int(s.get("scans", "0"))
    c.check("exit 0" in bulk and s.get("state") == "streaming" and bulk_scans >= 30,
            f"usbacm: the SCIP driver streams over libusb bulk transfers ({bulk_scans} scans in 4 s)",
            bulk[-600:])
    usb_line = [l for l in bulk.splitlines() if l.startswith("scip usb ")]
    ub = fields(usb_line[0][len("scip "):], "usb") if usb_line else {}
    c.check(ub.get("resets") == "1" and int(ub.get("transfers", "0")) > 0
            and ub.get("transfer_errors") == "0",
            "usbacm: the port reset on request, then clean bulk transfers", bulk[-600:])
    watch = b.get("usb3", "")
    w = fields(watch, "usb")
    c.check("exit 0" in watch and int(w.get("removals", "0")) >= 1
            and int(w.get("arrivals", "0")) >= 1,
            "usbacm: the unplug and replug seen as a removal and an arrival (kernel uevents)",
            watch[-400:])


def check_usbffs(c, b):
    listing = b.get("ffs1", "")
    u = fields(listing, "usb")
    c.check("exit 0" in listing and u.get("device") == "15d1:00ff" and u.get("serial") == "F0000001"
            and u.get("nodes") == "-",
            "usbffs: libusb finds the FunctionFS device by ids and serial (no kernel driver, no node)",
            listing[-400:])
    bulk = b.get("ffs2", "")
    s = fields(bulk, "scip")
    scans = int(s.get("scans", "0"))
    c.check("exit 0" in bulk and s.get("state") == "streaming" and scans >= 30
            and s.get("vendor", "").startswith("Hokuyo"),
            f"usbffs: the SCIP driver streams from a vendor-class interface over libusb ({scans} scans in 4 s)",
            bulk[-600:])
    usb_line = [l for l in bulk.splitlines() if l.startswith("scip usb ")]
    ub = fields(usb_line[0][len("scip "):], "usb") if usb_line else {}
    sim = fields(b.get("simffs", ""), "sim-sensor")
    c.check(ub.get("resets") == "1" and ub.get("transfer_errors") == "0"
            and int(sim.get("enables", "0")) >= 2 and int(sim.get("disables", "0")) >= 1,
            "usbffs: the port reset reaches the gadget (disabled, enabled again), then clean transfers",
            bulk[-400:] + b.get("simffs", "")[-300:])


def fields(text, prefix):
    out = {}
    for line in text.splitlines():
        if line.startswith(prefix + " "):
            for tok in line.split()[1:]:
                if "=" in tok:
                    k, v = tok.split("=", 1)
                    out[k] = v.strip('"')
    return out


def check_v4l2(c, b):
    """Returns the hand-off latency percentiles of the clean run (us)."""
    first = b.get("cam1", "")
    f = fields(first, "camera")
    c.check("exit 0" in first and f.get("driver") == "vivid" and f.get("format") == "YUYV"
            and f.get("width") == "640" and f.get("height") == "480",
            "v4l2: YUYV 640x480 negotiated on vivid, mmap streaming", first[-400:])
    frames = int(f.get("frames", "0"))
    c.check(frames >= 5, f"v4l2: frames delivered ({frames} in 3 s under emulation)", first[-400:])
    clean = all(f.get(k) == "0" for k in ("error_frames", "bad_size", "eio", "disconnects",
                                          "clock_not_monotonic", "stamps_backwards"))
    c.check(clean, "v4l2: no error frames, bad sizes, EIO, and monotonic increasing stamps", first[-400:])
    second = b.get("cam2", "")
    c.check("exit 1" in second and "offers none of the formats asked for (BGR9)" in second
            and "YUYV" in second, "v4l2: an unsupported format is refused, naming what the device offers",
            second[-400:])
    third = b.get("cam3", "")
    g = fields(third, "camera")
    n = lambda k: int(g.get(k, "0"))
    c.check("exit 0" in third and n("error_frames") >= 1,
            "v4l2: injected V4L2_BUF_FLAG_ERROR frames counted and requeued", third[-400:])
    c.check(n("sequence_gaps") >= 1, "v4l2: dropped buffers seen as sequence gaps", third[-400:])
    c.check(n("disconnects") >= 1 and n("opens") >= 2 and n("frames_after_disconnect") >= 1,
            "v4l2: a disconnect closes the node; it is reopened and streams again", third[-400:])
    rgbd = b.get("rgbd", "")
    r = fields(rgbd, "rgbd")
    m = lambda k: float(r.get(k, "0"))
    c.check("exit 0" in rgbd and m("pairs") >= 3 and m("mean_abs_dt_ms") <= 100.0,
            "v4l2: colour and depth nodes paired by timestamp within the tolerance", rgbd[-400:])
    c.check(m("depth_nonzero_share") > 0.0, "v4l2: the depth node's 16-bit values reach the frame", rgbd[-400:])
    p50, p99 = m("handoff_us_p50"), m("handoff_us_p99")
    c.check(0 < p50 <= p99 < 1e6,
            f"v4l2: RGB-D frame hand-off latency measured (p50 {p50:.0f} us, p99 {p99:.0f} us)",
            rgbd[-400:])
    return p50, p99


def rpdo(f, n):
    """(controlword, target velocity) of node n's RPDO1, or None."""
    if f[1] != 0x200 + n or len(f[2]) != 6:
        return None
    return int.from_bytes(f[2][:2], "little"), int.from_bytes(f[2][2:], "little", signed=True)


ROBOT_FILES = ["wire-before", "wire-drive", "wire-stop", "wire-term", "run.log", "status-before",
               "status-moving", "status-stopped", "enable", "goal", "goal-bad", "reenable",
               "report", "sim-drives.log", "scip.log", "mavlink.log"]


def check_robot(c, b, nodes, stop):
    """The robot scenario (robot.sh): strider run on the linux backend. Returns the summary."""
    runlog = b.get("run.log", "")
    c.check("exit 0" in runlog, "robot: strider run exited 0 after SIGTERM", runlog[-400:])
    c.check("every device up" in runlog, "robot: every device came up (lidar, IMU, four drives)",
            runlog[-400:])
    before = frames(b.get("wire-before", ""))
    c.check(len(before) > 50, "robot: candump recorded the bring-up", f"{len(before)} frames")
    started = all(first(before, 0x000, bytes([0x01, n])) is not None for n in nodes)
    c.check(started, "robot: every drive configured and started (NMT 000#01xx)")
    enabled_early = [f for f in before for n in nodes
                     if rpdo(f, n) is not None and (rpdo(f, n)[0] & 0x0F) == 0x0F]
    moving_early = [f for f in before for n in nodes if rpdo(f, n) is not None and rpdo(f, n)[1] != 0]
    gated = (started and not enabled_early and not moving_early
             and "state=disabled" in b.get("status-before", ""))
    c.check(gated, "robot: no drive enabled and no velocity before the operator's enable "
            "(ctl status: disabled)",
            f"{len(enabled_early)} enable frames, {len(moving_early)} moving; "
            + b.get("status-before", "")[:300])
    c.check(b.get("enable", "").rstrip().endswith("ok") and "goal queued" in b.get("goal", ""),
            "robot: ctl enable and ctl goal accepted", b.get("enable", "") + b.get("goal", ""))
    c.check(b.get("goal-bad", "").startswith("error:"), "robot: a malformed request is refused",
            b.get("goal-bad", ""))
    drive = frames(b.get("wire-drive", ""))
    commands = [f for f in drive for n in nodes
                if rpdo(f, n) is not None and rpdo(f, n)[0] == 0x000F and rpdo(f, n)[1] != 0]
    per_node = [sum(1 for f in commands if f[1] == 0x200 + n) for n in nodes]
    c.check(min(per_node) > 10, "robot: after the goal, every drive commanded (20x#0F00 + velocity)",
            f"per node {per_node}")
    c.check("state=enabled" in b.get("status-moving", ""), "robot: ctl status while driving: enabled",
            b.get("status-moving", "")[:300])
    st = frames(b.get("wire-stop", ""))
    qs = [all(any(rpdo(f, n) == (0x0002, 0) for f in st) for n in nodes)]
    cause = "e-stop" if stop == "gpio" else "operator stop"
    c.check(qs[0], f"robot: the {cause} quick-stops every drive (20x#020000000000)")
    c.check("state=safe stop" in b.get("status-stopped", "") and f"cause={cause}" in b.get("status-stopped", ""),
            f"robot: ctl status after the stop: safe stop, cause {cause}",
            b.get("status-stopped", "")[:300])
    term = frames(b.get("wire-term", ""))
    disabled = True
    decelerated = True
    for n in nodes:
        off = first(term, 0x200 + n, bytes(6))
        quiet = off is not None and first(term, 0x000, bytes([0x80, n]), after=off) is not None
        disabled = disabled and quiet
        last_enabled = [rpdo(f, n) for f in term if f[0] <= (off or 1 << 62)
                        and rpdo(f, n) is not None and rpdo(f, n)[0] == 0x000F]
        decelerated = decelerated and (not last_enabled or last_enabled[-1][1] == 0)
    moving_before_term = any(rpdo(f, n) is not None and rpdo(f, n)[1] != 0 for f in term for n in nodes)
    c.check(disabled, "robot: SIGTERM leaves every drive without torque (20x#000000000000) and "
            "pre-operational (000#80xx)")
    c.check(decelerated and moving_before_term,
            "robot: re-enabled after the stop, driving at SIGTERM, decelerated to zero before the "
            "disable", f"moving {moving_before_term}, decelerated {decelerated}")
    try:
        rep = json.loads(b.get("report", ""))
    except ValueError:
        rep = None
    c.check(rep is not None and rep["mission"]["backend"] == "linux"
            and rep["scheduler"]["mode"] == "realtime"
            and {t["name"] for t in rep["scheduler"]["tasks"]} >= {"imu", "estop", "navigate", "drive",
                                                                   "can_io", "scan_ingest", "chunking",
                                                                   "health", "mapping", "local_plan"},
            "robot: report.json: linux backend, real time, the whole task table",
            json.dumps(rep["scheduler"]["tasks"][:3]) if rep else "no report")
    c.check(rep is not None and rep["memory"]["heap_allocations_after_start"] == 0
            and rep["memory"]["refused_after_start"] == 0,
            "robot: the steady state on real kernel interfaces allocated nothing (counted)",
            json.dumps(rep["memory"]) if rep else "")
    ok = c.failed == 0
    return (f"target robot ok={1 if ok else 0} enable_gated={1 if gated else 0} "
            f"goal_commands={len(commands)} sigterm_disable={1 if disabled else 0}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--console", required=True)
    ap.add_argument("--arch", required=True)
    ap.add_argument("--presses", type=int, default=0)
    ap.add_argument("--scenarios", default="cia402")
    ap.add_argument("--robot-stop", default="gpio", choices=["gpio", "ctl"])
    args = ap.parse_args()
    with open(args.console, errors="replace") as f:
        console = f.read()
    c = Checks(f"{args.arch}: ")
    c.check("===GUEST-DONE===" in console, "the guest ran to the end",
            "see " + args.console)
    b = blocks(console)
    robot = None
    if "robot" in args.scenarios.split():
        rb = {k[len("robot-"):]: v for k, v in b.items() if k.startswith("robot-")}
        robot = check_robot(c, rb, [1, 2, 3, 4], args.robot_stop)
    med = mx = None
    if "cia402" in args.scenarios.split():
        med, mx = check_cia402(c, b, [1, 2, 3, 4], args.presses, args.arch == "arm64")
    if "odrive" in args.scenarios.split():
        check_odrive(c, b, [0, 1, 2, 3])
    if "usbacm" in args.scenarios.split():
        check_usbacm(c, b)
    h50 = h99 = None
    if "usbffs" in args.scenarios.split():
        check_usbffs(c, b)
    if "v4l2" in args.scenarios.split():
        h50, h99 = check_v4l2(c, b)
    fmt = (lambda v: "na" if v is None else f"{v:.0f}")
    print(f"target tests={c.n} failed={c.failed} estop_median_us={fmt(med)} estop_max_us={fmt(mx)} "
          f"camera_handoff_us_p50={fmt(h50)} camera_handoff_us_p99={fmt(h99)}")
    if robot is not None:
        print(robot.replace("ok=1", "ok=0") if c.failed else robot)
    return 0 if c.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
