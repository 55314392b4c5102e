# Sourced by the real-window scripts (gui-smoke, gui-resize, gui-device-lost,
# measure-fps). start_xvfb GEOMETRY NAME starts Xvfb on $DISPLAY with a
# screen of GEOMETRY (WxHxDEPTH), logs to $OUT/xvfb.log, adds its pid to the
# caller's `pids`, and waits until it accepts clients: on a busy machine that
# can take several seconds, and a window opened before then fails. NAME is
# the script's name for the message when it never does.
start_xvfb() {
    Xvfb "$DISPLAY" -screen 0 "$1" -nolisten tcp >"$OUT/xvfb.log" 2>&1 &
    pids+=($!)
    for _ in $(seq 1 100); do
        xdotool getdisplaygeometry >/dev/null 2>&1 && return 0
        sleep 0.2
    done
    echo "$2: Xvfb did not start"
    cat "$OUT/xvfb.log"
    exit 1
}
