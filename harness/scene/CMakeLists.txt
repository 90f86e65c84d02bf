# filled by the scene stage
