"""HDF5 run files: writing while acquiring, reading, listing, recovery, export and import."""
