# @package _global_
# The paper's values: every default of the schemas as it is.
profile: paper
