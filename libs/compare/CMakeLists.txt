# `nbv compare`'s library (issue 11): the strategy table (named config overlays), the grid of
# runs with its file, its resume rule and parallel child processes, its Slurm job script, and the
# results' tables and curves.
# It reads and writes files only -- run directories, configs, tables -- and runs no engine or
# simulator code: the CLI gives it a command line per run, and the runs are `nbv explore`. It
# reads summary.json through io's declarations of the run files (io::FieldReader).
nbv_add_module(compare
  SOURCES src/strategies.cpp src/grid.cpp src/results.cpp src/slurm.cpp
  PUBLIC_DEPS nbv::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS nbv::io yaml-cpp Threads::Threads
  EXPORT_SET simulation)
