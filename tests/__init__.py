"""The tests, in folders that mirror the packages; ``helpers`` holds what several of them share."""
