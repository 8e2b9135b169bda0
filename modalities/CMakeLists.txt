add_subdirectory(rgb)
add_subdirectory(depth)
add_subdirectory(gaze)
add_subdirectory(cam)
