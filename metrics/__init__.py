"""This stage is being written; the package exists so that installs succeed."""
