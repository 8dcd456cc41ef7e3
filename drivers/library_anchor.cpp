// Keeps the static library non-empty while its folders are filled in; removed once they have sources.
