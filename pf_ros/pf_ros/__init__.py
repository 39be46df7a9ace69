"""Programming by Feedback: the learner (posterior, noise model, query selection) and nodes."""
