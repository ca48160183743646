<robot name="r" xmlns:xmlns="u"/>
