# filled by the reference stage
