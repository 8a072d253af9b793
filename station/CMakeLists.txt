# station/ — the parts of the station, one library each (docs/architecture.md).
# Arrows point one way: plan, instruments and sim know nothing of the engine;
# run knows nothing of the virtual rig; jobs, the web UI (serve) and the CLI sit on top.
add_subdirectory(plan)
add_subdirectory(instruments)
add_subdirectory(sim)
add_subdirectory(rig)
add_subdirectory(run)
add_subdirectory(jobs)
add_subdirectory(serve)
add_subdirectory(app)
