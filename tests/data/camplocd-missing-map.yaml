# camplocd with a map that does not exist: exit 3 with a message naming it.
map: no-such.map
camera: {driver: pattern}
can: {transport: memory}
