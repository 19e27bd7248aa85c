"""Guided search of the design space: genomes of rule steps decoded on the start topology,
evaluated by the exploration stages, optimised by Optuna (``topofind search``)."""
