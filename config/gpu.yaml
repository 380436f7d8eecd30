# Merged over config/config.yaml (or config/paper.yaml) on a machine with a GPU, with
# profiles/gpu: the trainings in one job on the GPU, the learned cells' network there too.
# Other last bits than the CPU's: the device is part of the trainings' and cells' keys, so a
# GPU build never mixes with a CPU build in one store.
train:
  group: all
  device: cuda
