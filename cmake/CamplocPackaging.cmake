# The Debian package (CPack DEB generator): `cpack -G DEB` in a build tree
# writes camploc_<version>_<arch>.deb with the daemon, the camploc tool, the
# systemd unit, the sysusers file, the example configuration (a conffile in
# /etc/camploc/), the DBC and the sample camp scene (/usr/share/camploc/).
# tests/package.cmake installs and removes it (label "package").

# What the package adds to the install rules of the modules.
install(FILES ${PROJECT_SOURCE_DIR}/config/sites/sample-camp.scene.yaml
              ${PROJECT_SOURCE_DIR}/config/sites/sample-camp.routes
        DESTINATION ${CMAKE_INSTALL_DATADIR}/camploc/sites)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME camploc)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_CONTACT "camploc maintainers <camploc@localhost>")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# CPack writes the summary as the first line of Description and indents
# these lines below it.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "camplocd works out from camera frames which place of the camp the rover is
in, then its position and heading, and publishes them on the CAN bus; the
camploc tool builds its maps, runs the camp simulator and decodes CAN logs.")
# Library dependencies come from dpkg-shlibdeps on the installed binaries;
# systemd-sysusers (postinst) creates the service user.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd | systemd-standalone-sysusers")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_LIST_DIR}/deb/postinst ${CMAKE_CURRENT_LIST_DIR}/deb/prerm
    ${CMAKE_CURRENT_LIST_DIR}/deb/postrm ${CMAKE_CURRENT_LIST_DIR}/deb/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
if(IS_ABSOLUTE "${CMAKE_INSTALL_SYSCONFDIR}")
    # Configured with the /usr prefix: /etc is an absolute destination, which
    # CPack stages only through DESTDIR.
    set(CPACK_SET_DESTDIR ON)
else()
    set(CPACK_PRE_BUILD_SCRIPTS ${CMAKE_CURRENT_LIST_DIR}/deb/relocate-etc.cmake)
endif()
include(CPack)
