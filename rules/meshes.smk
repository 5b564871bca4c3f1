# Stage: meshes (rules to come)
