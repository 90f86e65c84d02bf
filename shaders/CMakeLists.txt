# shaders: filled by the probes stage
