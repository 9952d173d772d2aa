# Another project using skein's installed core: find_package(skein) and link skein::core.
cmake_minimum_required(VERSION 3.25)
project(skein_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(skein 0.1 REQUIRED)
add_executable(skein_consumer main.cc)
target_link_libraries(skein_consumer PRIVATE skein::core skein::config)
