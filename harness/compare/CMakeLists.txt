# filled by the compare stage
