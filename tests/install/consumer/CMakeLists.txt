# A project outside the tree that uses an installed fusion through find_package.
cmake_minimum_required(VERSION 3.16)
project(fusion_consumer LANGUAGES CXX)
find_package(fusion 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fusion::estimation fusion::nav fusion::time fusion::sensorlog
                                       fusion::sensors fusion::sim fusion::runtime)
