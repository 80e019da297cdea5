# a skill
# to come
