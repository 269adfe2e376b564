"""A run's life: the job that claims its directory, the training, checkpoint selection and the final
evaluation, the run directory's files and records, the resources a job takes and the progress it prints.
"""
