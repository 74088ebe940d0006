# camploc can decode | send.
target_sources(camploc PRIVATE camploc/can_commands.cpp)
install(FILES ${PROJECT_SOURCE_DIR}/config/camploc.dbc DESTINATION ${CMAKE_INSTALL_DATADIR}/camploc)
