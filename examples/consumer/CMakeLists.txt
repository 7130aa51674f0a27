# A program that uses an installed mercator: find_package(mercator) and the public headers only.
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<mercator's prefix>
#   cmake --build build-consumer && build-consumer/mercator_consumer in.off out.obj
cmake_minimum_required(VERSION 3.25)
project(mercator_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(mercator 0.1 REQUIRED)

add_executable(mercator_consumer main.cpp)
target_link_libraries(mercator_consumer PRIVATE mercator::mercator)
