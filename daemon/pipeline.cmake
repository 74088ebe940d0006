# The running daemon: the per-tick pipeline and the run loop that
# wires camera, CAN, signals and systemd around it. Part of camploc_daemon.
target_sources(camploc_daemon PRIVATE src/pipeline.cpp src/daemon_runner.cpp)
