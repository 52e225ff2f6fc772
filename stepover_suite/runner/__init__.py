"""Running controllers on tasks: one schedule (`experiment`), batches of repeats
(`batch`, `run`), worker pools, progress, videos and rendering, and what the command
lines share (`cli`)."""
