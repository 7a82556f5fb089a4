"""A ranking for the module-path test: Eq. 2's score itself, the default ranking without travel cost."""


def by_score(m, candidates):
    return candidates["score"]
