# A project that uses keylight as installed: find_package(Keylight CONFIG) and one include.
cmake_minimum_required(VERSION 3.20)
project(keylight_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Keylight 0.1 CONFIG REQUIRED)
add_executable(keylight_consumer main.cpp)
target_link_libraries(keylight_consumer PRIVATE Keylight::keylight)
