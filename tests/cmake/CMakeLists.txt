# A C++ project that uses samplekit as an installed CMake package (tests/python/test_c_abi.py).
cmake_minimum_required(VERSION 3.16)
project(samplekit_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(samplekit 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE samplekit::samplekit)
