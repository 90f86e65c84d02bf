# filled by the vulkan stage
