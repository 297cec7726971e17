"""Files: every output written whole or not at all (:mod:`.atomic`), safe
output names and directories (:mod:`.paths`), loaders that name the file in
every error (:mod:`.loading`), and the optional dependencies (:mod:`.extras`)."""
