"""sim_node: truth-dynamics simulator node for ps_guidance scenarios."""
