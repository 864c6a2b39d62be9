"""What the book shows: figures by topic, tables, prose made from numbers, the summaries of the
studies, the claims ledger, the paper's values and the systems whose answer is known."""

__all__ = ["plots", "tables", "prose", "summaries", "ledger", "paper", "known_answers"]
