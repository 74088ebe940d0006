# The Debian package (cmake/CamplocPackaging.cmake): built with cpack, then
# installed, run and removed with dpkg. Runs as root only (CI); skips with
# the reason otherwise.
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME package.deb_install_remove
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/deb-test.sh ${CMAKE_BINARY_DIR}
                ${PROJECT_VERSION})
    set_tests_properties(package.deb_install_remove PROPERTIES LABELS package
        SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 900)
endif()
