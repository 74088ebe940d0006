# camplocd with a guidance goal the map's site lacks: exit 2 (configuration
# error) with a message naming this file, the line and the key.
map: ../fuzz/corpus/map_file/hu-grey.map
camera: {driver: pattern}
can: {transport: memory}
guidance:
  goal: bakery
