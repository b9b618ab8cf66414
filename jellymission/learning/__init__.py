"""Learning to steer the swimmer: the Gymnasium environment, CFD data campaigns and their HDF5 datasets,
augmentation, offline discrete SAC, shipped policies and their evaluation."""
