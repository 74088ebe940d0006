# camplocd --check-config on a small real map (the fuzz seed corpus's): the
# configuration, the map and the goal are valid; no device is opened.
map: ../fuzz/corpus/map_file/hu-grey.map
camera: {driver: pattern}
can: {transport: memory}
