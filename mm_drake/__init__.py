"""mm_drake: a Drake model of the neural-network learning controller for two cooperating planar
manipulators of Chen, Mills and Smith (Chen, Mills & Smith, "Neural network learning control for
position and force tracking of multi-manipulator systems")."""
