#!/usr/bin/env bash
# The real-kernel target test bed: boots Debian's kernel in an emulated machine with a busybox
# initramfs holding strider-drive, can-utils' candump and the kernel modules, runs
# tests/target/guest.sh there (SocketCAN on vcan0, GPIO on the arm64 virt machine's PL061),
# presses the e-stop from here through the QEMU monitor (system_powerdown drives line 3), and
# checks the results (tests/target/analyse.py).
#
#   tests/target/run.sh --arch arm64 --drive build/jetson/app/strider-drive \
#       --robot build/jetson/app/strider-robot [--presses 24]
#   tests/target/run.sh --arch amd64 --drive build/host/app/strider-drive \
#       --robot build/host/app/strider-robot
# --robot adds the `robot` scenario (robot.sh: strider run on the linux backend), whose
# summary is printed last: target robot ok=1 enable_gated=1 goal_commands=N sigterm_disable=1
#
# Last line: target tests=N failed=M estop_median_us=... estop_max_us=... camera_handoff_us_p50=...
# camera_handoff_us_p99=...
# Exit 0 when every check passed, 1 when one failed, 77 (CTest: skipped) when something the
# stage needs is missing; the message names it. Kernels come from $STRIDER_KERNEL_CACHE
# (default /var/cache/strider/kernels, filled by scripts/setup --target); the arm64 libraries
# from the sysroot (scripts/setup --cross).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

arch="" drive="" robot_bin="" presses=24 work=""
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) arch="$2"; shift 2 ;;
    --drive) drive="$2"; shift 2 ;;
    --robot) robot_bin="$2"; shift 2 ;;
    --presses) presses="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done

skip() {
  echo "target: SKIPPED ($arch): $*"
  echo "target tests=0 failed=0 estop_median_us=na estop_max_us=na skipped=1"
  exit 77
}

case "$arch" in
  arm64)
    qemu=qemu-system-aarch64 qemu_pkg=qemu-system-arm console=ttyAMA0
    sysroot="${STRIDER_SYSROOT:-/var/cache/strider/sysroot-arm64}"
    busybox="$sysroot/bin/busybox" candump="$sysroot/usr/bin/candump"
    libdirs=("$sysroot/lib/aarch64-linux-gnu" "$sysroot/usr/lib/aarch64-linux-gnu")
    robot="$here/robot_arm64.yaml" scenarios="${STRIDER_TARGET_SCENARIOS:-cia402 usbacm usbffs v4l2}"
    ;;
  amd64)
    qemu=qemu-system-x86_64 qemu_pkg=qemu-system-x86 console=ttyS0
    sysroot="" busybox=/bin/busybox candump=/usr/bin/candump
    libdirs=(/lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu)
    robot="$here/robot_amd64.yaml" scenarios="${STRIDER_TARGET_SCENARIOS:-cia402 odrive usbacm usbffs v4l2}" presses=0
    ;;
  *) echo "run.sh: --arch arm64 or amd64" >&2; exit 2 ;;
esac
[ -n "$drive" ] && [ -x "$drive" ] || skip "no strider-drive binary for $arch at '${drive}' (build the target first)"
if [ -n "$robot_bin" ]; then
  [ -x "$robot_bin" ] || skip "no strider-robot binary for $arch at '${robot_bin}'"
  scenarios="${STRIDER_TARGET_SCENARIOS:-$scenarios robot}"
fi
command -v "$qemu" >/dev/null || skip "$qemu not installed (Debian package $qemu_pkg; scripts/setup --target)"
for tool in cpio python3 readelf modprobe depmod; do
  command -v "$tool" >/dev/null || skip "$tool not installed (scripts/setup --target)"
done
[ -x "$busybox" ] || skip "static busybox for $arch missing at $busybox (busybox-static; for arm64 the sysroot)"
[ -x "$candump" ] || skip "candump for $arch missing at $candump (can-utils; for arm64 the sysroot)"
cache="${STRIDER_KERNEL_CACHE:-/var/cache/strider/kernels}"
deb="$(ls "$cache"/linux-image-*-"$arch"_*_"$arch".deb 2>/dev/null | sort -V | tail -1)"
[ -n "$deb" ] || skip "no Debian $arch kernel package in $cache (scripts/setup --target downloads it)"

work="${work:-$(mktemp -d /tmp/strider-target-$arch.XXXXXX)}"
mkdir -p "$work"
kroot="$work/kernel"
if [ ! -d "$kroot/boot" ]; then
  dpkg -x "$deb" "$kroot" || skip "cannot unpack $deb"
fi
kver="$(ls "$kroot/lib/modules" | head -1)"
vmlinuz="$kroot/boot/vmlinuz-$kver"
[ -f "$vmlinuz" ] || skip "no kernel image in $deb"
depmod -b "$kroot" "$kver" || skip "depmod failed on $deb"

# --- the initramfs -------------------------------------------------------------------------
root="$work/root"
rm -rf "$root"
mkdir -p "$root"/{bin,dev,proc,sys,tmp,etc,lib,modules}
cp "$busybox" "$root/bin/busybox"
cp "$drive" "$root/bin/strider-drive"
cp "$candump" "$root/bin/candump"
if [ -n "$robot_bin" ]; then
  cp "$robot_bin" "$root/bin/strider-robot"
  mkdir -p "$root/config/models"
  # The shipped parameters with two changes for the guest, whose TCG vCPUs run 20 (amd64) to
  # 40 (arm64) times slower than a real core: the rate-group threads at normal priority (as
  # SCHED_FIFO threads the whole task table meets the kernel's real-time throttling, which
  # stalls the IMU task for tens of milliseconds) and the localizer matching 8 scans a second
  # instead of 40 (matching all takes most of a vCPU there and starves the IMU task).
  sed -e 's/^\(    sched_fifo:\) true/\1 false/' -e 's/^\(    max_rate_hz:\) 40 /\1 8 /' \
    "$here/../../config/default.yaml" > "$root/config/default.yaml"
  grep -q '^    sched_fifo: false' "$root/config/default.yaml" &&
    grep -q '^    max_rate_hz: 8 ' "$root/config/default.yaml" || {
    echo "target: config/default.yaml lacks the 'sched_fifo: true' or 'max_rate_hz: 40' line" >&2
    exit 1
  }
  cp "$here/../../config/models/"*.yml "$root/config/models/"
  cp "$here/robot.sh" "$here/robot_linux.yaml" "$here/mission_robot.yaml" "$root/"
fi

# Shared libraries: the NEEDED closure of both programs, found in the target's library folders,
# plus the program interpreter. Everything goes to /lib (LD_LIBRARY_PATH in the guest).
find_lib() {
  local d
  for d in "${libdirs[@]}"; do
    if [ -e "$d/$1" ]; then echo "$d/$1"; return 0; fi
  done
  return 1
}
declare -A seen=()
queue=("$root/bin/strider-drive" "$root/bin/candump")
[ -n "$robot_bin" ] && queue+=("$root/bin/strider-robot")
while [ ${#queue[@]} -gt 0 ]; do
  f="${queue[0]}"
  queue=("${queue[@]:1}")
  for lib in $(readelf -d "$f" 2>/dev/null | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p'); do
    [ -n "${seen[$lib]:-}" ] && continue
    seen[$lib]=1
    path="$(find_lib "$lib")" || skip "library $lib (needed by $(basename "$f")) not found for $arch"
    cp -L "$path" "$root/lib/$lib"
    queue+=("$root/lib/$lib")
  done
done
interp="$(readelf -l "$root/bin/strider-drive" | sed -n 's/.*Requesting program interpreter: \(.*\)\]/\1/p')"
[ -n "$interp" ] || skip "cannot read the program interpreter of $drive"
mkdir -p "$root$(dirname "$interp")"
ipath="$(find_lib "$(basename "$interp")")" || skip "program interpreter $interp not found"
cp -L "$ipath" "$root$interp"

# Kernel modules for SocketCAN, in dependency order.
: > "$root/modules.order"
for mod in vcan can-raw; do
  for ko in $(modprobe -d "$kroot" -S "$kver" --show-depends "$mod" | awk '$1 == "insmod" {print $2}'); do
    name="$(basename "$ko")"
    grep -qx "$name" "$root/modules.order" && continue
    cp "$ko" "$root/modules/$name"
    echo "$name" >> "$root/modules.order"
  done
done
[ -s "$root/modules.order" ] || skip "no SocketCAN modules (vcan, can-raw) in $deb"
# USB without hardware: the dummy host / device controller pair, the gadget framework with
# its ACM function (configfs) and the host's CDC-ACM driver: a Hokuyo-like USB serial device;
# and FunctionFS, for a vendor-class device served from user space.
# V4L2: the vivid test driver (a capture node with error injection) and its dependencies.
for mod in configfs dummy_hcd usb_f_acm usb_f_fs cdc_acm vivid; do
  deps="$(modprobe -d "$kroot" -S "$kver" --show-depends "$mod" 2>/dev/null)" ||
    skip "kernel module $mod missing in $deb (the usbacm / usbffs / v4l2 scenarios need it)"
  for ko in $(echo "$deps" | awk '$1 == "insmod" {print $2}'); do
    name="$(basename "$ko")"
    grep -qx "$name" "$root/modules.order" && continue
    cp "$ko" "$root/modules/$name"
    echo "$name" >> "$root/modules.order"
  done
done

cp "$robot" "$root/robot.yaml"
cp "$here/robot_odrive.yaml" "$root/robot_odrive.yaml"
cp "$here/guest.sh" "$root/guest.sh"
printf 'ARCH=%s\nPRESSES=%s\nSCENARIOS="%s"\n' "$arch" "$presses" "$scenarios" > "$root/etc/target.conf"
cat > "$root/init" <<'EOF'
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/bin LD_LIBRARY_PATH=/lib
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mount -t tmpfs tmp /tmp
sh /guest.sh
poweroff -f
EOF
chmod +x "$root/init" "$root/guest.sh"
(cd "$root" && find . | cpio -o -H newc --quiet) > "$work/initramfs.cpio" || skip "cpio failed"

# --- boot, press, collect ---------------------------------------------------------------------
log="$work/console.log"
mon="$work/monitor.sock"
rm -f "$log" "$mon"
machine=()
if [ "$arch" = arm64 ]; then
  machine=(-M virt -cpu cortex-a57)
fi
start=$(date +%s)
"$qemu" "${machine[@]}" -smp 2 -m 1024 -accel tcg,thread=multi -kernel "$vmlinuz" \
  -initrd "$work/initramfs.cpio" -append "console=$console panic=-1 quiet" \
  -display none -serial "file:$log" -monitor "unix:$mon,server,nowait" -no-reboot &
qpid=$!

python3 - "$log" "$mon" "$presses" "$qpid" <<'EOF'
import os, socket, sys, time
log, mon, presses, qpid = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
def alive():
    try:
        os.kill(qpid, 0)
        return True
    except OSError:
        return False
def text():
    try:
        with open(log, errors="replace") as f:
            return f.read()
    except OSError:
        return ""
deadline = time.time() + 300
def press(times, gap):
    s = socket.socket(socket.AF_UNIX)
    s.connect(mon)
    for i in range(times):
        s.sendall(b"system_powerdown\n")
        time.sleep(gap)
    s.close()
# The cia402 scenario asks for `presses` presses, the robot scenario for one while it drives.
pressed = robot_pressed = False
while time.time() < deadline and alive():
    console = text()
    if presses > 0 and not pressed and "===ESTOP-READY===" in console:
        press(presses, 1.2)
        pressed = True
        print(f"target: pressed the e-stop {presses} times", flush=True)
    if presses > 0 and not robot_pressed and "===ROBOT-ESTOP===" in console:
        press(1, 0.5)
        robot_pressed = True
        print("target: pressed the e-stop under the running robot", flush=True)
    time.sleep(0.2)
if alive():
    print("target: the guest did not finish within 300 s; stopping it", flush=True)
    os.kill(qpid, 9)
EOF
wait $qpid 2>/dev/null
echo "target: $arch guest ran $(( $(date +%s) - start )) s; console log $log"
if grep -q "===SETUP-FAILED" "$log"; then
  tail -20 "$log"
fi
python3 "$here/analyse.py" --console "$log" --arch "$arch" --presses "$presses" \
  --scenarios "$scenarios" --robot-stop "$([ "$presses" -gt 0 ] && echo gpio || echo ctl)"
