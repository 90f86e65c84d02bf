# filled by the measure stage
