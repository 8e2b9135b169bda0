# An out-of-tree modality plugin, built against an installed egom2p (docs/adding-a-modality.md).
cmake_minimum_required(VERSION 3.20)
project(egom2p_imu_plugin LANGUAGES CXX)

find_package(egom2p REQUIRED)
egom2p_add_plugin(NAME imu SRCS imu_modality.cpp LINK egom2p::models)
