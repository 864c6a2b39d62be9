"""What the book shows: figures by topic, tables, prose made from numbers, the summaries of the
studies, the open choices and the mechanism, the claims ledger, the answer, the paper's values
and the systems whose answer is known."""

__all__ = ["plots", "tables", "prose", "summaries", "open_choices", "ledger", "answer", "paper",
           "known_answers", "follower"]
