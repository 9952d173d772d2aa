# Deployment on companion computers: the per-host override file (skein-agent --host-config), the
# install rules of /etc/skein and the systemd units, the Debian package (CPack), and its tests.

# --- What the package adds to the install(TARGETS ...) of the top-level CMakeLists --------------
# The PKI tool (with the governance it signs, found next to it) and the documentation.
install(PROGRAMS ${CMAKE_SOURCE_DIR}/common/tools/skein-pki DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_SOURCE_DIR}/config/security/governance.xml
  DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME skein-pki-governance.xml)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/config/README.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
# System files at absolute paths, in their own component "system" that a plain `cmake --install`
# leaves out (so an install under another prefix writes nothing into /etc): the package has it,
# `cmake --install BUILD --component system` installs it by hand.
set(SKEIN_ETC_DIR /etc/skein CACHE PATH "where the package puts the default configs")
set(SKEIN_SYSTEMD_DIR /lib/systemd/system CACHE PATH "where the package puts the systemd units")
file(GLOB SKEIN_SHIPPED_CONFIGS ${CMAKE_SOURCE_DIR}/config/*.yaml)
install(FILES ${SKEIN_SHIPPED_CONFIGS} ${CMAKE_SOURCE_DIR}/packaging/skein.env
  ${CMAKE_SOURCE_DIR}/packaging/host.yaml
  DESTINATION ${SKEIN_ETC_DIR} COMPONENT system EXCLUDE_FROM_ALL)
install(FILES ${CMAKE_SOURCE_DIR}/packaging/systemd/skein-agent@.service
  ${CMAKE_SOURCE_DIR}/packaging/systemd/skein-netem.service
  ${CMAKE_SOURCE_DIR}/packaging/systemd/skein-ground.service
  DESTINATION ${SKEIN_SYSTEMD_DIR} COMPONENT system EXCLUDE_FROM_ALL)

# --- The Debian package: `cpack -G DEB` in the build dir (one .deb, both components) -----------
# Every file under /etc is a conffile: dpkg keeps an operator's edits across upgrades.
set(SKEIN_CONFFILES "")
foreach(f ${SKEIN_SHIPPED_CONFIGS} skein.env host.yaml)
  get_filename_component(name ${f} NAME)
  string(APPEND SKEIN_CONFFILES "${SKEIN_ETC_DIR}/${name}\n")
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/debian/conffiles "${SKEIN_CONFFILES}")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME skein)
set(CPACK_PACKAGE_VENDOR "skein")
set(CPACK_PACKAGE_CONTACT "skein maintainers <skein@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "UAV swarm formation control over Fast DDS")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "skein flies a UAV swarm in formation over Fast DDS.
 skein-agent (one per UAV, e.g. on its companion computer), skein-netem (link emulator and
 lockstep clock) and skein-ground (mission and SQLite recording), with systemd units, default
 configs in /etc/skein and a per-host override file.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# adduser: the postinst's system user; python3 is not needed by the binaries.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL aarch64)
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
endif()
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/debian/conffiles
  ${CMAKE_SOURCE_DIR}/packaging/debian/postinst ${CMAKE_SOURCE_DIR}/packaging/debian/prerm
  ${CMAKE_SOURCE_DIR}/packaging/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_GROUPING ALL_COMPONENTS_IN_ONE)
set(CPACK_COMPONENTS_ALL Unspecified system)
set(CPACK_STRIP_FILES ON)
include(CPack)

# --- Tests ----------------------------------------------------------------------------------------
# package.deb: cpack, then dpkg -i + apt-get -f install into a debootstrap chroot (cached under
# packaging_cache/ in the build dir), systemd-analyze verify, a mission with the installed
# package, purge. arm64.qemu_mission: skein-agent cross-built for arm64, flying under qemu with
# this build's netem and ground station. Both need root, network for the first run, and skip
# (exit 77) without their tools. Not for the sanitizer build or a cross build.
if(NOT SKEIN_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME package.deb COMMAND ${CMAKE_SOURCE_DIR}/tests/packaging/deb_chroot.sh
    --build-dir ${CMAKE_BINARY_DIR})
  set_tests_properties(package.deb PROPERTIES LABELS package TIMEOUT 1200 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77)
  add_test(NAME arm64.qemu_mission COMMAND ${CMAKE_SOURCE_DIR}/tests/packaging/arm64_qemu.sh
    --host-build ${CMAKE_BINARY_DIR})
  # Label arm64, left out of the default test preset: a cold run cross-builds skein-agent for about
  # 30 min on 2 cores (`ctest --test-dir build -L arm64` runs it).
  set_tests_properties(arm64.qemu_mission PROPERTIES LABELS arm64 TIMEOUT 3600 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77)
endif()
