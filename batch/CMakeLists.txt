# batch/
