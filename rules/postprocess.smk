# Stage: postprocess (rules to come)
