# Crazyflie links: the Link interface chosen by URI (radio://, udp://, sim://), the Crazyradio
# driver on libusb-1.0, and their tests (tests/crtp/, the radio against a fake USB transport).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_library(skein_crtp_link
  common/src/crtp/uri.cc
  common/src/crtp/link.cc
  common/src/crtp/crazyradio.cc
  common/src/crtp/libusb_transport.cc
  common/src/crtp/radio_link.cc
  common/src/crtp/udp_link.cc
  common/src/crtp/sim_link.cc)
target_link_libraries(skein_crtp_link PUBLIC skein_crtp PRIVATE PkgConfig::LIBUSB
  $<BUILD_INTERFACE:skein_warnings>)
add_library(skein::crtp_link ALIAS skein_crtp_link)

skein_gtest(skein_crtp_link_tests LIBS skein_crtp_link SOURCES
  tests/crtp/uri_test.cc
  tests/crtp/crazyradio_test.cc
  tests/crtp/udp_link_test.cc
  tests/crtp/sim_link_test.cc)
