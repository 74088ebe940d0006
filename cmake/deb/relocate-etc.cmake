# CPack pre-build script (CPACK_PRE_BUILD_SCRIPTS): a build configured with
# a prefix other than /usr installs the example configuration relative to the
# prefix (GNUInstallDirs maps sysconfdir to /etc only for the /usr prefix),
# which CPack stages as usr/etc. A Debian package keeps it in /etc, where
# its conffiles entry points, so move it there.
set(_stage "${CPACK_TEMPORARY_INSTALL_DIRECTORY}")
if(EXISTS "${_stage}/usr/etc")
    file(MAKE_DIRECTORY "${_stage}/etc")
    file(GLOB _entries RELATIVE "${_stage}/usr/etc" "${_stage}/usr/etc/*")
    foreach(_e IN LISTS _entries)
        file(RENAME "${_stage}/usr/etc/${_e}" "${_stage}/etc/${_e}")
    endforeach()
    file(REMOVE_RECURSE "${_stage}/usr/etc")
endif()
if(NOT EXISTS "${_stage}/etc/camploc/camplocd.yaml")
    message(FATAL_ERROR "camploc package: ${_stage}/etc/camploc/camplocd.yaml is missing "
        "(the conffile of the package)")
endif()
