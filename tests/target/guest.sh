#!/bin/sh
# Runs inside the emulated machine (busybox initramfs, started by init). Scenarios, each with
# can-utils' candump recording the wire as an independent peer:
#   cia402   strider-drive drive-test (the real stack) against strider-drive sim-drives (four
#            simulated CiA 402 drives, a separate process) on vcan0; on arm64 the host presses
#            the e-stop (QEMU's power button, PL061 line 3) PRESSES times meanwhile; then the
#            drives' process is frozen (heartbeat loss), then vcan0 goes down / is deleted and
#            re-created (link loss, ENODEV)
#   odrive   the same stack with the ODrive CANSimple protocol (amd64)
#   usbacm   a USB gadget (dummy_hcd, configfs ACM function) whose device side runs a simulated
#            Hokuyo (strider-drive sim-sensor scip on /dev/ttyGS0), read by the SCIP driver
#            through the host side's CDC-ACM tty (strider-drive sensor-check on /dev/ttyACM0);
#            libusb finds it by ids and serial, maps it to its tty, resets it, and the SCIP
#            driver reads the bulk endpoints directly (cdc_acm detached); then it is unplugged
#            and plugged back in under the running driver, the uevents counted
#   usbffs   a vendor-class gadget made with FunctionFS (sim-sensor scip --ffs on a bulk pair),
#            which no kernel driver claims: libusb finds it by ids and serial, resets it, and
#            the SCIP driver reads it over bulk transfers
#   robot    strider-robot run on the linux backend (robot.sh): the whole task table against
#            sim-drives on vcan0 and sim-sensor devices on ptys; enable gating, a goal through
#            strider ctl, an e-stop press (arm64) or an operator stop, SIGTERM
#   v4l2     the V4L2 capture driver on vivid (strider-drive sensor-check camera): format
#            negotiation, mmap streaming, an unsupported format refused, then vivid's error
#            injection (V4L2_BUF_FLAG_ERROR frames, dropped buffers, a disconnect)
# Results go to the console as gzip + base64 blocks between markers; the host checks them.
# /etc/target.conf sets ARCH, PRESSES, SCENARIOS.
. /etc/target.conf
say() { echo "target-guest: $*"; }

emit() {  # emit NAME FILE
  echo "===BEGIN $1==="
  if [ -f "$2" ]; then gzip -c "$2" | base64; fi
  echo "===END $1==="
}

for m in $(cat /modules.order); do
  case "$m" in
    # Two vivid instances with a capture node each: a camera's colour and depth streams.
    vivid.ko) insmod "/modules/$m" n_devs=2 node_types=0x1,0x1 || say "insmod $m failed" ;;
    *) insmod "/modules/$m" || say "insmod $m failed" ;;
  esac
done
vcan_up() { ip link add dev vcan0 type vcan && ip link set up vcan0; }
if ! vcan_up; then
  say "cannot create vcan0"
  echo "===SETUP-FAILED vcan0==="
  exit 1
fi
[ -e /dev/gpiochip0 ] && say "gpio: $(ls /dev/gpiochip*)"

run_cia402() {
  candump -L vcan0 > /tmp/wire1.log 2>/dev/null &
  dump=$!
  strider-drive sim-drives --robot /robot.yaml > /tmp/sim.log 2>&1 &
  sim=$!
  strider-drive drive-test --robot /robot.yaml --out /tmp/dt --reenable-every 0.5 \
    --speed 0.2 --period 1.5 > /tmp/dt.log 2>&1 &
  dt=$!
  sleep 6  # drives booted, configured and enabled
  if [ "$PRESSES" -gt 0 ]; then
    echo "===ESTOP-READY==="
    # The host presses the button PRESSES times, 1.2 s apart, starting when it reads the line
    # above (the guest's clock runs at the host's pace).
    sleep $((PRESSES * 12 / 10 + 3))
  fi
  # A drive controller that hangs: its process frozen for 1 s (heartbeats stop).
  echo "===MARK heartbeat-loss==="
  kill -STOP $sim
  sleep 1
  kill -CONT $sim
  sleep 5  # lost, reconfigured, re-enabled
  kill $dump
  # The link goes down and comes back; then the interface vanishes and is re-created.
  candump -L vcan0 > /tmp/wire2.log 2>/dev/null &
  dump=$!
  sleep 1
  echo "===MARK link-down==="
  ip link set vcan0 down
  sleep 1
  ip link set vcan0 up
  sleep 1
  candump -L vcan0 >> /tmp/wire2.log 2>/dev/null &
  dump2=$!
  sleep 4
  echo "===MARK link-deleted==="
  kill $dump $dump2 2>/dev/null
  ip link del vcan0
  sleep 1
  vcan_up
  candump -L vcan0 > /tmp/wire3.log 2>/dev/null &
  dump=$!
  sleep 5
  kill -TERM $dt
  wait $dt
  echo "drive-test exit $?" >> /tmp/dt.log
  kill -TERM $sim
  wait $sim
  kill $dump
  emit wire1 /tmp/wire1.log
  emit wire2 /tmp/wire2.log
  emit wire3 /tmp/wire3.log
  emit report /tmp/dt/drive_report.json
  emit dtlog /tmp/dt.log
  emit simlog /tmp/sim.log
  if [ "$ARCH" = arm64 ]; then
    # The GPIO chip vanishes under a running robot (its driver unbound): the e-stop line can no
    # longer be read, which must count as pressed.
    strider-drive sim-drives --robot /robot.yaml > /tmp/sim2.log 2>&1 &
    sim=$!
    strider-drive drive-test --robot /robot.yaml --out /tmp/vanish --speed 0.2 \
      > /tmp/vanish.log 2>&1 &
    dt=$!
    sleep 5
    echo "===MARK gpio-unbind==="
    for d in /sys/bus/amba/drivers/pl061_gpio /sys/bus/platform/drivers/pl061_gpio; do
      [ -e "$d/9030000.pl061" ] && echo 9030000.pl061 > "$d/unbind"
    done
    [ -e /dev/gpiochip0 ] && say "gpiochip0 still there after unbind"
    sleep 2
    kill -TERM $dt
    wait $dt
    echo "drive-test exit $?" >> /tmp/vanish.log
    kill -TERM $sim
    wait $sim
    emit report-vanish /tmp/vanish/drive_report.json
    emit vanishlog /tmp/vanish.log
  fi
}

run_odrive() {
  candump -L vcan0 > /tmp/wire-od.log 2>/dev/null &
  dump=$!
  strider-drive sim-drives --robot /robot_odrive.yaml > /tmp/sim-od.log 2>&1 &
  sim=$!
  strider-drive drive-test --robot /robot_odrive.yaml --out /tmp/od --reenable-every 0.5 \
    --speed 0.2 --period 1.5 > /tmp/od.log 2>&1 &
  dt=$!
  sleep 6
  echo "===MARK odrive-heartbeat-loss==="
  kill -STOP $sim
  sleep 1
  kill -CONT $sim
  sleep 5
  kill -TERM $dt
  wait $dt
  echo "drive-test exit $?" >> /tmp/od.log
  kill -TERM $sim
  wait $sim
  kill $dump
  emit wire-odrive /tmp/wire-od.log
  emit report-odrive /tmp/od/drive_report.json
  emit odlog /tmp/od.log
}

# A USB gadget on the dummy controller: the Hokuyo's vendor id and strings, one ACM function.
# Its device side is /dev/ttyGS0; the same kernel's host side enumerates it as /dev/ttyACM0.
gadget=/sys/kernel/config/usb_gadget/hokuyo
usb_gadget() {
  case "$1" in
    up)
      mount -t configfs none /sys/kernel/config 2>/dev/null
      mkdir -p "$gadget/strings/0x409" "$gadget/configs/c.1/strings/0x409" \
        "$gadget/functions/acm.usb0" || return 1
      echo 0x15d1 > "$gadget/idVendor"
      echo 0x0000 > "$gadget/idProduct"
      echo "Hokuyo Data Flex for USB" > "$gadget/strings/0x409/manufacturer"
      echo "URG-Series USB Driver" > "$gadget/strings/0x409/product"
      echo "H0000001" > "$gadget/strings/0x409/serialnumber"
      echo "ACM" > "$gadget/configs/c.1/strings/0x409/configuration"
      ln -s "$gadget/functions/acm.usb0" "$gadget/configs/c.1/" || return 1
      ls /sys/class/udc > /tmp/udc
      [ -s /tmp/udc ] || return 1
      cat /tmp/udc > "$gadget/UDC"
      ;;
    unplug) echo "" > "$gadget/UDC" ;;
    plug) cat /tmp/udc > "$gadget/UDC" ;;
  esac
}

# usbacm: the SCIP driver reads a simulated Hokuyo through the kernel's USB stack (CDC-ACM);
# then the device is unplugged and plugged back in while the driver reads it.
run_usbacm() {
  if ! usb_gadget up; then
    echo "===SETUP-FAILED usb-gadget==="
    return
  fi
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    [ -e /dev/ttyACM0 ] && [ -e /dev/ttyGS0 ] && break
    sleep 0.5
  done
  say "usb: $(ls /dev/ttyACM* /dev/ttyGS* 2>&1 | tr '\n' ' ')"
  strider-drive sim-sensor scip --tty /dev/ttyGS0 > /tmp/simscip.log 2>&1 &
  sim=$!
  sleep 0.5
  strider-drive sensor-check scip --device /dev/ttyACM0 --seconds 4 > /tmp/acm1.out 2>&1
  echo "exit $?" >> /tmp/acm1.out
  # libusb: the device found by its ids and serial and mapped to its tty; then the SCIP driver
  # on the bulk endpoints (cdc_acm detached), after a port reset; cdc_acm takes it back after.
  strider-drive sensor-check usb --usb 15d1:0000:H0000001 > /tmp/usb1.out 2>&1
  echo "exit $?" >> /tmp/usb1.out
  strider-drive sensor-check scip --usb 15d1:0000:H0000001 --usb-reset --seconds 4 \
    > /tmp/usb2.out 2>&1
  echo "exit $?" >> /tmp/usb2.out
  for _ in 1 2 3 4 5 6 7 8 9 10; do [ -e /dev/ttyACM0 ] && break; sleep 0.5; done
  strider-drive sensor-check usb --usb 15d1 --watch 7 > /tmp/usb3.out 2>&1 &
  watch=$!
  strider-drive sensor-check scip --device /dev/ttyACM0 --seconds 9 > /tmp/acm2.out 2>&1 &
  chk=$!
  sleep 3
  echo "===MARK usb-unplug==="
  usb_gadget unplug
  sleep 1
  usb_gadget plug
  wait $chk
  echo "exit $?" >> /tmp/acm2.out
  wait $watch
  echo "exit $?" >> /tmp/usb3.out
  kill -TERM $sim
  wait $sim
  emit acm1 /tmp/acm1.out
  emit acm2 /tmp/acm2.out
  emit usb1 /tmp/usb1.out
  emit usb2 /tmp/usb2.out
  emit usb3 /tmp/usb3.out
  emit simscip /tmp/simscip.log
}

# usbffs: a vendor-class USB device that no kernel driver claims, made with FunctionFS: the
# gadget's function is strider-drive sim-sensor scip --ffs (a Hokuyo's SCIP on a bulk pair). The
# host side reaches it through libusb only: found by ids and serial, reset, read.
ffs=/sys/kernel/config/usb_gadget/vendor
run_usbffs() {
  mount -t configfs none /sys/kernel/config 2>/dev/null
  [ -e "$gadget/UDC" ] && echo "" > "$gadget/UDC" 2>/dev/null  # the ACM gadget lets go
  ls /sys/class/udc | head -1 > /tmp/udc
  if ! mkdir -p "$ffs/strings/0x409" "$ffs/configs/c.1/strings/0x409" "$ffs/functions/ffs.scip"; then
    echo "===SETUP-FAILED usb-ffs==="
    return
  fi
  echo 0x15d1 > "$ffs/idVendor"
  echo 0x00ff > "$ffs/idProduct"
  echo "Strider test bed" > "$ffs/strings/0x409/manufacturer"
  echo "SCIP over FunctionFS" > "$ffs/strings/0x409/product"
  echo "F0000001" > "$ffs/strings/0x409/serialnumber"
  echo "FFS" > "$ffs/configs/c.1/strings/0x409/configuration"
  ln -s "$ffs/functions/ffs.scip" "$ffs/configs/c.1/"
  mkdir -p /dev/ffs-scip
  mount -t functionfs scip /dev/ffs-scip || { echo "===SETUP-FAILED functionfs==="; return; }
  strider-drive sim-sensor scip --ffs /dev/ffs-scip --seconds 20 > /tmp/simffs.log 2>&1 &
  sim=$!
  for _ in 1 2 3 4 5 6 7 8 9 10; do [ -e /dev/ffs-scip/ep1 ] && break; sleep 0.3; done
  cat /tmp/udc > "$ffs/UDC" || say "ffs: bind failed"
  sleep 1
  strider-drive sensor-check usb --usb 15d1:00ff > /tmp/ffs1.out 2>&1
  echo "exit $?" >> /tmp/ffs1.out
  strider-drive sensor-check scip --usb 15d1:00ff:F0000001 --usb-reset --seconds 4 \
    > /tmp/ffs2.out 2>&1
  echo "exit $?" >> /tmp/ffs2.out
  echo "" > "$ffs/UDC"
  kill -TERM $sim
  wait $sim
  emit ffs1 /tmp/ffs1.out
  emit ffs2 /tmp/ffs2.out
  emit simffs /tmp/simffs.log
}

# v4l2: the capture driver on vivid's first video node, YUYV 640x480: streaming, then vivid's
# error injection while it streams (error frames, most buffers dropped for a second, a disconnect).
run_v4l2() {
  dev=""
  for n in /sys/class/video4linux/video*; do
    if grep -q "vivid" "$n/name" 2>/dev/null && [ -z "$dev" ]; then dev="/dev/$(basename "$n")"; fi
  done
  [ -n "$dev" ] || dev=/dev/video0
  say "v4l2: $dev $(cat /sys/class/video4linux/$(basename "$dev")/name 2>/dev/null)"
  strider-drive sensor-check camera --device "$dev" --seconds 3 > /tmp/cam1.out 2>&1
  echo "exit $?" >> /tmp/cam1.out
  strider-drive sensor-check camera --device "$dev" --format BGR9 --seconds 1 > /tmp/cam2.out 2>&1
  echo "exit $?" >> /tmp/cam2.out
  strider-drive sensor-check camera --device "$dev" --seconds 7 --vivid-faults > /tmp/cam3.out 2>&1
  echo "exit $?" >> /tmp/cam3.out
  # The RGB-D camera: colour from the first instance, Y16 "depth" from the second, paired by
  # their timestamps (two free-running instances: within 100 ms under emulation).
  depth=""
  for n in /sys/class/video4linux/video*; do
    d="/dev/$(basename "$n")"
    [ "$d" != "$dev" ] && grep -q "vivid" "$n/name" 2>/dev/null && [ -z "$depth" ] && depth="$d"
  done
  strider-drive sensor-check rgbd --device "$dev" --depth "$depth" --depth-format Y16 --pair-ms 100 \
    --seconds 4 > /tmp/rgbd.out 2>&1
  echo "exit $?" >> /tmp/rgbd.out
  emit cam1 /tmp/cam1.out
  emit cam2 /tmp/cam2.out
  emit cam3 /tmp/cam3.out
  emit rgbd /tmp/rgbd.out
}

run_robot() {
  mkdir -p /dev/pts
  mount -t devpts devpts /dev/pts 2>/dev/null
  estop=ctl
  [ "$PRESSES" -gt 0 ] && estop=gpio
  if [ "$ARCH" = arm64 ]; then
    # The cia402 scenario unbinds the PL061 at its end (the vanishing chip); bind it again.
    for d in /sys/bus/amba/drivers/pl061_gpio /sys/bus/platform/drivers/pl061_gpio; do
      [ -e "$d" ] && [ ! -e "$d/9030000.pl061" ] && echo 9030000.pl061 > "$d/bind" 2>/dev/null
    done
    for _ in 1 2 3 4 5 6 7 8 9 10; do [ -e /dev/gpiochip0 ] && break; sleep 0.3; done
    say "robot: gpio $(ls /dev/gpiochip* 2>&1 | tr '\n' ' ')"
  fi
  ip link show vcan0 > /dev/null 2>&1 || vcan_up
  BIN=/bin/strider-robot CANDUMP=/bin/candump OUT=/tmp/robot ESTOP=$estop HERE=/ \
    PARAMS=/config/default.yaml sh /robot.sh
  for f in /tmp/robot/*.log /tmp/robot/*.txt; do
    [ -f "$f" ] && emit "robot-$(basename "$f" | sed 's/\.txt$//; s/\.log$//; s/^run$/run.log/; s/^sim-drives$/sim-drives.log/; s/^scip$/scip.log/; s/^mavlink$/mavlink.log/')" "$f"
  done
  emit robot-report /tmp/robot/run/report.json
}

for s in $SCENARIOS; do
  say "scenario $s"
  "run_$s"
done
echo "===GUEST-DONE==="
