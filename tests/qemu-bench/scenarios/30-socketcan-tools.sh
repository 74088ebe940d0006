# Scenario 1 (the part without the daemon): camploc's SocketCAN transport
# and command receiver on vcan0, against can-utils.
# - camploc-bench-probe can-receiver runs camploc's CommandReceiver on a
#   SocketCanBus and acknowledges every command addressed to camploc;
# - a reset-belief command built here from the protocol document (CRC-8/
#   SAE-J1850 computed in bash, independently of the codec) and sent with
#   `cansend` is accepted;
# - `camploc can send reset-belief --interface vcan0` puts exactly the
#   frame the document predicts on the bus (seen by `candump`) and prints
#   the acknowledgement;
# - malformed commands sent with `cansend` (bad CRC, 2 data bytes, unknown
#   command code, a repeated counter) are rejected, each counted under its
#   reason, and acknowledged with that reason;
# - `camploc can decode` of the candump log decodes the acknowledgements.
set -euo pipefail
bench_vcan0

# bench_crc8 (CRC-8/SAE-J1850 written in bash from docs/can-protocol.md,
# independently of the codec) and bench_command (a command frame's payload)
# come from the camplocd scenarios' library; checked here against the
# catalogue value of CRC-8/SAE-J1850 first.
. "$CAMPLOC_ROOT/tests/qemu-bench/camplocd-lib.sh"
[[ $(bench_crc8 0x31 0x32 0x33 0x34 0x35 0x36 0x37 0x38 0x39) == 4B ]] || { echo "crc8 self-check failed"; exit 1; }
id=$bench_command_id

rm -f /tmp/can.log /tmp/rx.ready
candump -L vcan0 >/tmp/can.log &
dump=$!
camploc-bench-probe can-receiver --interface vcan0 --commands 6 --timeout 60 \
    --ready-file /tmp/rx.ready >/tmp/rx.out 2>&1 &
rx=$!
for _ in $(seq 100); do [[ -e /tmp/rx.ready ]] && break; sleep 0.1; done
sleep 0.3

good0=$(bench_command 0 1)
echo "reset-belief, counter 0 (from the document): $id#$good0"
cansend vcan0 "$id#$good0"
sleep 0.3
good1=$(bench_command 1 1)
camploc can send reset-belief --interface vcan0 --counter 1 | tee /tmp/send.out
grep -q "acknowledged: accepted (command counter 1)" /tmp/send.out
bad_crc=$(bench_command 2 1)
bad_crc=${bad_crc:0:14}$(printf '%02X' $((0x${bad_crc:14:2} ^ 0x5A)))
cansend vcan0 "$id#$bad_crc"; sleep 0.3       # bad CRC
cansend vcan0 "$id#F201"; sleep 0.3           # 2 data bytes
cansend vcan0 "$id#$(bench_command 2 9)"; sleep 0.3   # code 9: unknown command
cansend vcan0 "$id#$(bench_command 2 1)"; sleep 0.3   # counter 2 again: bad counter
wait "$rx"
sleep 0.3
kill "$dump"
wait "$dump" || true
cat /tmp/rx.out
cat /tmp/can.log
grep -q "stats: accepted=2 bad_crc=1 bad_counter=1 unknown_command=1 wrong_length=1 invalid_argument=0 rejected=4" /tmp/rx.out
grep -q "vcan0 $id#$good1\$" /tmp/can.log || { echo "camploc can send did not send $id#$good1"; exit 1; }
[[ $(grep -c "vcan0 0CFF5580#" /tmp/can.log) == 6 ]] || { echo "expected 6 acknowledgements on the bus"; exit 1; }
camploc can decode /tmp/can.log | tee /tmp/decoded.txt || true
for r in accepted bad-crc bad-counter unknown-command wrong-length; do
    grep -q "CommandAck .*Result=[0-9]*($r)" /tmp/decoded.txt || { echo "no acknowledgement with result $r decoded"; exit 1; }
done
echo "SocketCAN transport and command receiver work on vcan0"
