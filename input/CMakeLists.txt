# ats_input — reading what a person hands to ATS: a regular file below a size limit,
# UTF-8 text without control characters (docs/architecture.md: below every library).
ats_library(input)
