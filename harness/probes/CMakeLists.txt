# filled by the probes stage
