# filled by the model stage
