# The tools that compose the components (DESIGN.md style rule 9: only they may link several):
# afford_tools, the pieces the offline tools share; afford_eval, the evaluations; afford_pipeline,
# every node in one process (the main job) and the planning scenarios; afford_draw, affordances
# over a view to a PNG.
add_subdirectory(offline)
add_subdirectory(eval)
add_subdirectory(pipeline)
add_subdirectory(draw)
