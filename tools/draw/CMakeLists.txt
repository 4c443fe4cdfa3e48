# afford_draw: affordances over a view to a PNG, perception and the hierarchy in-process.
add_executable(afford_draw draw_main.cpp)
target_link_libraries(afford_draw PRIVATE afford_tools)
