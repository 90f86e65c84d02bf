# filled by the runner stage
