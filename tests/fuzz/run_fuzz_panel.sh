#!/usr/bin/env bash
# Builds the panel's libFuzzer target (tests/fuzz/fuzz_panel.cpp: the HTTP request parser with the access rules
# and the WebSocket frame reader of `tnav panel`) with clang (-fsanitize=fuzzer,address,undefined; host code, so
# exceptions on) and runs it for a bounded time, seeded with browser-like handshakes, requests and frames
# written here. Usage: run_fuzz_panel.sh SOURCE_DIR WORK_DIR [SECONDS]
# Exit: 0 clean run, 77 clang/libFuzzer not available (ctest SKIP), anything else a crash or build failure.
set -euo pipefail
src=${1:?source dir}
work=${2:?work dir}
secs=${3:-10}
source "$src/tests/fuzz/fuzz_common.sh"
fuzz_build fuzz_panel -isystem /usr/include/eigen3 -- "$src/tests/fuzz/fuzz_panel.cpp" "$src/host_sim/panel_protocol.cpp" \
  "$src/firmware/app/nav/wind.cpp"
# Seeds (the first byte picks how the stream is cut; 0: whole): what Chromium sends for the page, the feed's
# handshake with and without Origin, a rebinding Host, and masked frames (ping, close 1000, fragmented text).
printf '\0GET /?token=0123456789abcdef0123456789abcdef HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nConnection: keep-alive\r\nUser-Agent: Mozilla/5.0\r\nAccept: text/html\r\n\r\n' > "$work/corpus/page"
printf '\0GET /ws?token=0123456789abcdef0123456789abcdef HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nConnection: Upgrade\r\nPragma: no-cache\r\nUpgrade: websocket\r\nOrigin: http://127.0.0.1:8080\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Extensions: permessage-deflate; client_max_window_bits\r\n\r\n' > "$work/corpus/ws"
printf '\0GET /ws?token=0123456789abcdef0123456789abcdef HTTP/1.1\r\nHost: evil.example:8080\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n' > "$work/corpus/rebind"
printf '\0GET /state?token=0123456789abcdef0123456789abcdef HTTP/1.1\r\nHost: localhost:8080\r\nOrigin: http://evil.example\r\n\r\n' > "$work/corpus/state"
printf '\3\1\5\2\x89\x83\1\2\3\4\x60\x60\x60\x88\x82\1\2\3\4\2\xea' > "$work/corpus/ping_close"
printf '\0\x01\x82\0\0\0\0he\x89\x80\0\0\0\0\x80\x83\0\0\0\0llo\x83\x80\0\0\0\0' > "$work/corpus/fragments"
fuzz_run fuzz_panel 4096
