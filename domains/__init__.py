"""Planning domains, one package each (``grocery``): a domain's PDDL, its data and its
semantics live together."""
