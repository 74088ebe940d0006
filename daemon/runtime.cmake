# The daemon's runtime pieces: loop pacing, latency statistics, the mode
# machine, signals, systemd notification and real-time settings.
target_sources(camploc_daemon PRIVATE
    src/fixed_rate_loop.cpp src/latency.cpp src/mode_machine.cpp src/realtime.cpp
    src/signals.cpp src/systemd_notifier.cpp)
target_link_libraries(camploc_daemon PRIVATE PkgConfig::SYSTEMD Threads::Threads)
