# A faulty plugin for the plugin test: it registers a modality under a built-in's name.
cmake_minimum_required(VERSION 3.20)
project(egom2p_duplicate_plugin LANGUAGES CXX)

find_package(egom2p REQUIRED)
egom2p_add_plugin(NAME duplicate_rgb SRCS duplicate_rgb.cpp LINK egom2p::models)
